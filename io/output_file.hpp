// The files a command writes, all of them or none (docs/decisions.md, "Outputs: all or none,
// never a replaced device"). What is at an output's path decides how it is written:
// - a regular file, or nothing yet: a temporary beside it (PATH.partial-PID-N), renamed over it at
//   commit, so that a reader never sees half a file and a failed command leaves what was there;
// - a symbolic link: followed (up to 40 links, as the kernel does), and its target replaced so;
//   the link stays a link;
// - a FIFO or a character device (/dev/null, a terminal, /dev/full): written directly, at commit;
// - "-", /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N: the process's own descriptor (a
//   shell's redirection keeps its meaning), written directly at commit;
// - a directory, a block device or a socket: refused, naming it.
// Every write and close is checked. A failure throws onyx::Error "cannot write 'PATH': REASON"
// (REASON from strerror) and removes every temporary and every directory the set created.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace onyx {

class OutputFiles {
 public:
  OutputFiles() = default;
  // An uncommitted set removes its temporaries and the (still empty) directories it created.
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  // Declares an output before it is written (before rendering): what is at `path` is checked and
  // a regular output's temporary created, so that a path that cannot be written fails before any
  // work. `what` names the output in messages ("--stats"). Two outputs that are one file (one
  // path twice, a link and its target, a hard link, "-" and /dev/stdout) are refused naming both.
  void declare(const std::string& path, const std::string& what);
  // Creates the directory (and its missing parents) that later outputs go into; the ones it
  // created are removed again if the set is not committed. An existing non-directory is refused.
  void make_directory(const std::string& dir, const std::string& what);
  // The whole content of an output. A path not declared is declared now (as the output `what`,
  // or named by its path). A regular output is written to its temporary now; a direct one is kept
  // until commit. An output is written once: a second write to the same file is refused.
  void write(const std::string& path, std::string_view bytes, const std::string& what = "");
  // Makes every written output appear: the direct ones are written, then the temporaries renamed
  // over their targets. Outputs declared but never written are dropped. After a failure nothing
  // more is written and the temporaries left are removed.
  void commit();
  // Some output is the process's standard output (the command's messages then belong on stderr).
  bool writes_stdout() const;

  // How an output is written (the classification above).
  enum class Kind { Replace, Device, Descriptor };
  struct Output {
    std::string path;  // as given
    std::string what;  // the option or role naming it in messages
    Kind kind = Kind::Replace;
    std::string target;  // Replace: the file renamed over (links followed); Device: the path opened
    std::string temp;    // Replace: the temporary beside the target
    int fd = -1;         // Replace: the open temporary until written; Descriptor: the descriptor
    std::string id;      // the file's identity: "dev:ino" when it exists, else its absolute path
    bool written = false;
    std::string bytes;  // Device and Descriptor: the content, written at commit
  };

 private:
  Output& find_or_declare(const std::string& path, const std::string& what);
  void fail_and_clean(const std::string& message);
  void clean();

  std::vector<Output> outputs_;
  std::vector<std::string> created_dirs_;  // outermost first
  bool committed_ = false;
};

// One output written whole: declared, written and committed at once. Throws onyx::Error.
void write_output_file(const std::string& path, std::string_view bytes);

}  // namespace onyx
