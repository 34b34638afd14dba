// The outputs of a command (io/output_file.hpp): what is at the path decides how it is written
// (a regular file replaced whole, a link's target replaced, a FIFO or character device written
// directly, "-" the process's standard output); every write and close is checked, a failure
// names the path and the reason and leaves no temporary; a set's outputs appear all or none; two
// outputs that are one file are refused before anything is written.
//
// The character devices are private copies made with mknod in the test's folder when the test
// may make them (as root): a regression that renamed over a device must not replace the
// machine's /dev/full. Without mknod, the machine's own is used (a user cannot replace it).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "framebuffer/error.hpp"
#include "io/output_file.hpp"
#include "io/stats_json.hpp"

namespace onyx {
namespace {

namespace fs = std::filesystem;

class OutputFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("onyx_output_file_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // The folder's entries other than `keep`: a temporary left behind shows here.
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  // A character device like /dev/full (1, 7) or /dev/null (1, 3), private to the test if mknod
  // is allowed, else the machine's.
  std::string device(const std::string& name, unsigned minor) const {
    const std::string p = path(name);
    if (::mknod(p.c_str(), S_IFCHR | 0666, makedev(1, minor)) == 0) return p;
    return minor == 7 ? "/dev/full" : "/dev/null";
  }

  fs::path dir_;
};

std::string read_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void put_file(const std::string& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Expects f() to throw onyx::Error with every part in its message.
template <typename F>
void expect_error(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

TEST_F(OutputFilesTest, ARegularFileIsReplacedWholeKeepingItsPermissions) {
  const std::string p = path("o.json");
  put_file(p, "old");
  ::chmod(p.c_str(), 0640);
  write_output_file(p, "new content");
  EXPECT_EQ(read_file(p), "new content");
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_EQ(entries(), std::vector<std::string>{"o.json"});  // no temporary left
}

TEST_F(OutputFilesTest, ASymbolicLinkIsFollowedAndStaysALink) {
  const std::string target = path("target.json"), link = path("link.json");
  put_file(target, "old");
  fs::create_symlink("target.json", link);  // relative: resolved from the link's folder
  write_output_file(link, "through the link");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_file(target), "through the link");
  // A dangling link: its target is created, the link kept.
  const std::string dangling = path("dangling.json");
  fs::create_symlink("created.json", dangling);
  write_output_file(dangling, "created");
  EXPECT_TRUE(fs::is_symlink(dangling));
  EXPECT_EQ(read_file(path("created.json")), "created");
}

TEST_F(OutputFilesTest, AFifoIsWrittenDirectlyAndStaysAFifo) {
  const std::string fifo = path("stream");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = read_file(fifo); });  // opening for reading waits for the writer
  write_output_file(fifo, "{\"streamed\": true}\n");
  reader.join();
  EXPECT_EQ(got, "{\"streamed\": true}\n");
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(entries(), std::vector<std::string>{"stream"});
}

TEST_F(OutputFilesTest, ACharacterDeviceIsWrittenDirectly) {
  const std::string null = device("null", 3);
  write_output_file(null, "discarded");
  struct stat st {};
  ASSERT_EQ(::lstat(null.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << null << " was replaced";
}

TEST_F(OutputFilesTest, AFullDeviceFailsWithTheReason) {
  const std::string full = device("full", 7);
  expect_error(
      [&] {
        write_json_file(full, nlohmann::json{{"a", 1}});
      },
      {"cannot write '" + full + "'", "No space left on device"});
  struct stat st {};
  ASSERT_EQ(::lstat(full.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << full << " was replaced";
}

// A temporary's write failing: the file size limit (RLIMIT_FSIZE) makes write(2) fail with EFBIG,
// as a full disk makes it fail with ENOSPC, on the real file system path of the temporary.
TEST_F(OutputFilesTest, AFailedWriteOfATemporaryLeavesTheFileAsItWas) {
  const std::string p = path("big.json");
  put_file(p, "old");
  rlimit old_limit{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // the write fails instead of the signal
  rlimit small = old_limit;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_output_file(p, std::string(100000, 'x'));
  } catch (const Error& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(message.find("cannot write '" + p + "': File too large"), std::string::npos) << message;
  EXPECT_EQ(read_file(p), "old");
  EXPECT_EQ(entries(), std::vector<std::string>{"big.json"});  // the temporary is gone
}

TEST_F(OutputFilesTest, AllOutputsOrNone) {
  const std::string image = path("o.png"), stats = path("o.json");
  put_file(stats, "old stats");
  const std::string full = device("full", 7);
  {
    OutputFiles out;
    out.declare(image, "--out");
    out.declare(stats, "--stats");
    out.declare(full, "--trace");
    out.write(image, "picture");
    out.write(stats, "stats");
    out.write(full, "trace");
    expect_error([&] { out.commit(); }, {"cannot write '" + full + "'", "No space left on device"});
  }
  EXPECT_FALSE(fs::exists(image));
  EXPECT_EQ(read_file(stats), "old stats");
  std::vector<std::string> left = entries();
  std::erase(left, "full");
  EXPECT_EQ(left, std::vector<std::string>{"o.json"});
  // A set that is never committed (the command failed while rendering) leaves nothing either.
  {
    OutputFiles out;
    out.declare(image, "--out");
    out.make_directory(path("dump/passes"), "--dump-passes");
    out.write(path("dump/passes/000.png"), "pass");
    out.write(image, "picture");
  }
  EXPECT_FALSE(fs::exists(image));
  EXPECT_FALSE(fs::exists(path("dump"))) << "the directories it made are removed";
}

TEST_F(OutputFilesTest, TwoOutputsThatAreOneFileAreRefusedBeforeWriting) {
  const std::string p = path("o.png");
  {
    OutputFiles out;
    out.declare(p, "--out");
    expect_error([&] { out.declare(p, "--stats"); }, {"--out '" + p + "' and --stats '" + p + "' name the same file"});
  }
  put_file(p, "old");
  fs::create_symlink("o.png", path("link.png"));
  fs::create_hard_link(p, path("hard.png"));
  for (const std::string& other : {path("link.png"), path("hard.png"), path("./o.png")}) {
    OutputFiles out;
    out.declare(p, "--out");
    expect_error([&] { out.declare(other, "--stats"); }, {"--stats '" + other + "' are the same file"});
  }
  {
    OutputFiles out;
    out.declare("-", "--stats");
    expect_error([&] { out.declare("/dev/stdout", "--trace"); }, {"--stats '-' and --trace '/dev/stdout'"});
  }
  // A file written twice through a set (a dump named like --out) is refused too.
  OutputFiles out;
  out.declare(path("new.png"), "--out");
  out.write(path("new.png"), "a");
  expect_error([&] { out.write(path("new.png"), "b", "--dump-buffers"); },
               {"--out and --dump-buffers name the same file"});
  EXPECT_EQ(read_file(p), "old");
}

TEST_F(OutputFilesTest, PathsThatCannotBeOutputsAreNamed) {
  expect_error([&] { write_output_file(dir_.string(), "x"); }, {"'" + dir_.string() + "' is a directory"});
  expect_error([&] { write_output_file(path("no/such/dir/x.png"), "x"); },
               {"cannot write '" + path("no/such/dir/x.png") + "'",
                "the directory '" + path("no/such/dir") + "' does not exist"});
  put_file(path("file"), "");
  expect_error([&] { write_output_file(path("file/x.png"), "x"); }, {"'" + path("file") + "' is not a directory"});
  fs::create_symlink("loop", path("loop"));
  expect_error([&] { write_output_file(path("loop"), "x"); }, {"too many levels of symbolic links"});
  OutputFiles out;
  expect_error([&] { out.make_directory(path("file"), "--dump-buffers"); },
               {"--dump-buffers '" + path("file") + "' is not a directory"});
}

// Standard output as an output: the descriptor itself, so a shell's redirection to a file keeps
// its place (the text follows what was already written to it).
TEST_F(OutputFilesTest, DashIsStandardOutput) {
  const std::string p = path("stdout.txt");
  const int saved = ::dup(1);
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::write(fd, "before\n", 7), 7);
  ::dup2(fd, 1);
  ::close(fd);
  bool stdout_seen = false;
  std::string message;
  try {
    OutputFiles out;
    out.declare("-", "--stats");
    stdout_seen = out.writes_stdout();
    out.write("-", "{}\n");
    out.commit();
    write_output_file("/dev/stdout", "again\n");
  } catch (const Error& e) {
    message = e.what();
  }
  ::dup2(saved, 1);
  ::close(saved);
  EXPECT_EQ(message, "");
  EXPECT_TRUE(stdout_seen);
  EXPECT_EQ(read_file(p), "before\n{}\nagain\n");
}

}  // namespace
}  // namespace onyx
