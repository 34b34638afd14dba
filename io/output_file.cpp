#include "io/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <system_error>

#include "pipeline/api.hpp"

namespace onyx {
namespace {

namespace fs = std::filesystem;

std::string in_quotes(const std::string& path) { return "'" + path + "'"; }

// "cannot write 'PATH'", naming the file replaced when a link led to it.
std::string cannot_write(const OutputFiles::Output& o) {
  std::string s = "cannot write " + in_quotes(o.path);
  if (!o.target.empty() && o.target != o.path && o.kind == OutputFiles::Kind::Replace)
    s += " (the link's target " + in_quotes(o.target) + ")";
  return s;
}

std::string reason(int err) { return std::strerror(err); }

// The descriptor a path names, or -1: "-" and /dev/stdout are 1, /dev/stderr 2, /dev/fd/N and
// /proc/self/fd/N are N. Written to as they are: reopening /dev/stdout would start a redirected
// file over at its beginning instead of where the shell's descriptor stands.
int descriptor_of(const std::string& path) {
  if (path == "-" || path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (const std::string_view prefix : {std::string_view("/dev/fd/"), std::string_view("/proc/self/fd/")}) {
    if (path.size() <= prefix.size() || path.compare(0, prefix.size(), prefix) != 0) continue;
    int fd = -1;
    const char* first = path.data() + prefix.size();
    const char* last = path.data() + path.size();
    const auto r = std::from_chars(first, last, fd);
    if (r.ec == std::errc() && r.ptr == last && fd >= 0) return fd;
  }
  return -1;
}

std::string identity(const struct stat& st) {
  return "i:" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
}

// Writes all of `bytes` to fd; 0 or the errno of the write that failed.
int write_all(int fd, std::string_view bytes) {
  const char* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, std::min<size_t>(left, size_t{1} << 30));
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  return 0;
}

// Closes fd; 0 or close's errno (a file system that reports a failed write only at close).
int close_checked(int fd) { return ::close(fd) == 0 ? 0 : errno; }

}  // namespace

OutputFiles::~OutputFiles() {
  if (!committed_) clean();
}

void OutputFiles::clean() {
  for (Output& o : outputs_) {
    if (o.kind != Kind::Replace) continue;
    if (o.fd >= 0) ::close(o.fd);
    o.fd = -1;
    if (!o.temp.empty()) ::unlink(o.temp.c_str());
    o.temp.clear();
  }
  // Innermost first; a directory something else has written into since is not empty and stays.
  for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) ::rmdir(it->c_str());
  created_dirs_.clear();
}

void OutputFiles::fail_and_clean(const std::string& message) {
  clean();
  committed_ = true;  // nothing more to undo
  throw Error(message);
}

void OutputFiles::declare(const std::string& path, const std::string& what) {
  Output o;
  o.path = path;
  o.what = what;
  auto fail = [&](const std::string& why) { throw Error("cannot write " + in_quotes(path) + ": " + why); };
  if (path.empty()) throw Error((what.empty() ? std::string("an output") : what) + ": the path is empty");
  struct stat st {};
  if (const int fd = descriptor_of(path); fd >= 0) {
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags == -1 || (flags & O_ACCMODE) == O_RDONLY || ::fstat(fd, &st) != 0)
      fail("descriptor " + std::to_string(fd) + " is not open for writing");
    o.kind = Kind::Descriptor;
    o.fd = fd;
    o.id = identity(st);
  } else {
    // Follow links to the file that is replaced (the kernel's limit of 40 links).
    std::string p = path;
    bool exists = false;
    for (int links = 0;; ++links) {
      if (::lstat(p.c_str(), &st) == 0) {
        exists = true;
        if (!S_ISLNK(st.st_mode)) break;
        if (links == 40) fail("too many levels of symbolic links");
        std::error_code ec;
        const fs::path to = fs::read_symlink(p, ec);
        if (ec) fail("cannot read the link " + in_quotes(p) + ": " + ec.message());
        p = to.is_absolute() ? to.string() : (fs::path(p).parent_path() / to).string();
        continue;
      }
      // Nothing there yet: a new file (the folder's check below names a missing or non-folder parent).
      const int e = errno;
      if (e != ENOENT && e != ENOTDIR) fail(p == path ? reason(e) : in_quotes(p) + ": " + reason(e));
      exists = false;
      break;
    }
    o.target = p;
    if (exists) {
      if (S_ISDIR(st.st_mode)) fail(in_quotes(p) + " is a directory");
      if (S_ISBLK(st.st_mode))
        fail(in_quotes(p) + " is a block device (outputs are regular files, FIFOs or character devices)");
      if (S_ISSOCK(st.st_mode))
        fail(in_quotes(p) + " is a socket (outputs are regular files, FIFOs or character devices)");
      o.kind = S_ISREG(st.st_mode) ? Kind::Replace : Kind::Device;
      o.id = identity(st);
    } else {
      o.kind = Kind::Replace;
      fs::path dir = fs::path(p).parent_path();
      if (dir.empty()) dir = ".";
      struct stat ds {};
      if (::stat(dir.c_str(), &ds) != 0) {
        const int e = errno;
        fail(e == ENOENT ? "the directory " + in_quotes(dir.string()) + " does not exist"
                         : in_quotes(dir.string()) + ": " + reason(e));
      }
      if (!S_ISDIR(ds.st_mode)) fail(in_quotes(dir.string()) + " is not a directory");
      std::error_code ec;
      o.id = "p:" + (fs::canonical(dir, ec) / fs::path(p).filename()).string();
      if (ec) fail(in_quotes(dir.string()) + ": " + ec.message());
    }
  }
  for (const Output& other : outputs_)
    if (other.id == o.id) {
      const std::string a = other.what.empty() ? "an output" : other.what;
      const std::string b = what.empty() ? "another output" : what;
      throw Error(a + " " + in_quotes(other.path) + " and " + b + " " + in_quotes(path) +
                  (other.path == path ? " name the same file" : " are the same file") +
                  ": the outputs of a command must be different files");
    }
  if (o.kind == Kind::Replace) {
    // The temporary beside its target (the rename stays in one file system), made new (O_EXCL):
    // another command writing the same file at the same time has its own.
    static std::atomic<int> counter{0};
    const std::string stem = o.target + ".partial-" + std::to_string(::getpid()) + "-";
    for (int attempt = 0; o.fd < 0; ++attempt) {
      o.temp = stem + std::to_string(counter++);
      o.fd = ::open(o.temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (o.fd < 0 && (errno != EEXIST || attempt == 100)) {
        const int e = errno;
        o.temp.clear();
        fail("cannot create its temporary beside it: " + reason(e));
      }
    }
    // A replaced file keeps its permissions; a new one has the umask's.
    if (::lstat(o.target.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::fchmod(o.fd, st.st_mode & 07777) != 0) {
      const int e = errno;
      ::close(o.fd);
      ::unlink(o.temp.c_str());
      fail("cannot give its temporary the file's permissions: " + reason(e));
    }
  }
  outputs_.push_back(std::move(o));
}

void OutputFiles::make_directory(const std::string& dir, const std::string& what) {
  const std::string name = (what.empty() ? std::string("the directory") : what) + " " + in_quotes(dir);
  if (dir.empty()) throw Error(name + ": the path is empty");
  std::vector<fs::path> missing;  // innermost first
  for (fs::path q = fs::path(dir).lexically_normal(); !q.empty() && q != q.root_path(); q = q.parent_path()) {
    struct stat st {};
    if (::stat(q.c_str(), &st) == 0) break;
    const int e = errno;
    if (e != ENOENT) throw Error(name + ": " + in_quotes(q.string()) + ": " + reason(e));
    missing.push_back(q);
    if (!q.has_parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (::mkdir(it->c_str(), 0777) == 0) {
      created_dirs_.push_back(it->string());
    } else if (const int e = errno; e != EEXIST) {
      throw Error(name + ": cannot create " + in_quotes(it->string()) + ": " + reason(e));
    }
  }
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    const int e = errno;
    throw Error(name + ": " + reason(e));
  }
  if (!S_ISDIR(st.st_mode)) throw Error(name + " is not a directory");
}

OutputFiles::Output& OutputFiles::find_or_declare(const std::string& path, const std::string& what) {
  for (Output& o : outputs_)
    if (o.path == path) return o;
  declare(path, what);
  return outputs_.back();
}

void OutputFiles::write(const std::string& path, std::string_view bytes, const std::string& what) {
  if (committed_) throw Error("cannot write " + in_quotes(path) + ": the command's outputs are already complete");
  Output& o = find_or_declare(path, what);
  if (o.written) {
    const std::string by = what.empty() ? std::string("another output") : what;
    throw Error((o.what.empty() ? std::string("an output") : o.what) + " and " + by + " name the same file " +
                in_quotes(path) + ": the outputs of a command must be different files");
  }
  o.written = true;
  if (o.kind != Kind::Replace) {
    o.bytes.assign(bytes.data(), bytes.size());
    return;
  }
  const int fd = o.fd;
  o.fd = -1;
  if (const int e = write_all(fd, bytes)) {
    ::close(fd);
    fail_and_clean(cannot_write(o) + ": " + reason(e));
  }
  if (const int e = close_checked(fd)) fail_and_clean(cannot_write(o) + ": " + reason(e));
}

void OutputFiles::commit() {
  if (committed_) return;
  // The outputs that cannot be taken back first: while one of them fails, no file is replaced yet.
  for (Output& o : outputs_) {
    if (!o.written || o.kind == Kind::Replace) continue;
    if (o.kind == Kind::Descriptor) {
      std::cout.flush();  // what the program printed before stays before the output
      std::cerr.flush();
      if (const int e = write_all(o.fd, o.bytes)) fail_and_clean(cannot_write(o) + ": " + reason(e));
    } else {
      const int fd = ::open(o.target.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
      if (fd < 0) {
        const int e = errno;
        fail_and_clean(cannot_write(o) + ": " + reason(e));
      }
      if (const int e = write_all(fd, o.bytes)) {
        ::close(fd);
        fail_and_clean(cannot_write(o) + ": " + reason(e));
      }
      if (const int e = close_checked(fd)) fail_and_clean(cannot_write(o) + ": " + reason(e));
    }
    o.bytes.clear();
    o.bytes.shrink_to_fit();
  }
  for (Output& o : outputs_) {
    if (o.kind != Kind::Replace) continue;
    if (!o.written) {  // declared, never written: nothing to produce
      ::close(o.fd);
      o.fd = -1;
      ::unlink(o.temp.c_str());
      o.temp.clear();
      continue;
    }
    if (::rename(o.temp.c_str(), o.target.c_str()) != 0) {
      const int e = errno;
      fail_and_clean(cannot_write(o) + ": " + reason(e));
    }
    o.temp.clear();
  }
  committed_ = true;
}

bool OutputFiles::writes_stdout() const {
  for (const Output& o : outputs_)
    if (o.kind == Kind::Descriptor && o.fd == 1) return true;
  return false;
}

void write_output_file(const std::string& path, std::string_view bytes) {
  OutputFiles out;
  out.write(path, bytes);
  out.commit();
}

}  // namespace onyx
