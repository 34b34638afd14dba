// The command-line side of onyx's programs (the onyx CLI and the studies): one argument reader,
// usage errors with exit status 2, and a progress line on a terminal. Every program prints its
// errors as "PROGRAM: message" followed by "(run 'PROGRAM --help' for usage)".
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace onyx::cli {

// Prints "program: msg" and the --help hint to stderr and exits with status 2.
[[noreturn]] void usage_error(std::string_view program, const std::string& msg);

// The arguments from argv[first] on, one at a time:
//   for (ArgReader a("onyx", argc, argv, 2); a.next();)
//     if (a.is("--out")) out = a.value();
//     else if (a.is("--width")) w = a.int_value(1, 16384);
//     else if (a.positional()) input = a.arg();
//     else a.unknown();
// Every failure is a usage error naming the option and the value. An option is given once: a
// second --out (or --width, --alpha, ...) is a usage error naming it, unless the reader was made
// with the option among its `repeatable` ones (--set KEY=VALUE, --hw KEY=VALUE, ...).
class ArgReader {
 public:
  ArgReader(std::string program, int argc, char** argv, int first = 1,
            std::initializer_list<std::string_view> repeatable = {});
  bool next();
  const std::string& arg() const { return arg_; }
  // arg() is `flag`; the second time a flag that is not repeatable matches (at another
  // argument), a usage error.
  bool is(std::string_view flag);
  bool is_help() const { return arg_ == "-h" || arg_ == "--help"; }
  bool positional() const { return !arg_.empty() && arg_[0] != '-'; }
  std::string value();                                             // the option's value: the next argument
  int int_value(int lo, int hi);                                   // an integer in [lo, hi]
  double double_value(double lo, double hi);                       // a finite number in [lo, hi]
  std::pair<std::string, std::string> key_value();                 // KEY=VALUE, KEY not empty
  [[noreturn]] void unknown(std::string_view context = "") const;  // "unknown option 'X'[ for CONTEXT]"
  [[noreturn]] void error(const std::string& msg) const { usage_error(program_, msg); }
  const std::string& program() const { return program_; }
  int index() const { return i_; }  // of arg() in argv

 private:
  std::string program_;
  int argc_;
  char** argv_;
  int i_;
  std::string arg_;
  std::vector<std::string_view> repeatable_;
  std::vector<std::pair<std::string, int>> seen_;  // each option matched, and at which argument
};

// The integer or number in `text` (whole text, finite, in range); usage error naming `what`.
int parse_int(std::string_view program, const std::string& what, const std::string& text, int lo, int hi);
double parse_double(std::string_view program, const std::string& what, const std::string& text, double lo, double hi);
// KEY=VALUE split at the first '='; usage error naming `what` when there is none or KEY is empty.
std::pair<std::string, std::string> split_key_value(std::string_view program, const std::string& what,
                                                    const std::string& text);

// The path's extension, lower-cased, is one of `exts` (".png", ...).
bool has_extension(const std::string& path, std::initializer_list<const char*> exts);

// "\rPROGRAM: [######......] done/total UNIT" on stderr while stderr is a terminal, at most 101
// updates, a newline at the end; nothing otherwise. Callable as a progress callback.
class Progress {
 public:
  Progress(std::string program, std::string unit);
  void operator()(int64_t done, int64_t total);
  // As above, with a stage name in place of the unit ("radiosity shot 3/200").
  void operator()(const std::string& stage, int64_t done, int64_t total);

 private:
  std::string program_, unit_;
  bool tty_;
  int last_ = -1;
};

}  // namespace onyx::cli
