#include "io/cli.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace onyx::cli {

void usage_error(std::string_view program, const std::string& msg) {
  std::cerr << program << ": " << msg << "\n(run '" << program << " --help' for usage)\n";
  std::exit(2);
}

ArgReader::ArgReader(std::string program, int argc, char** argv, int first,
                     std::initializer_list<std::string_view> repeatable)
    : program_(std::move(program)), argc_(argc), argv_(argv), i_(first - 1), repeatable_(repeatable) {}

bool ArgReader::is(std::string_view flag) {
  if (arg_ != flag) return false;
  if (std::find(repeatable_.begin(), repeatable_.end(), flag) != repeatable_.end()) return true;
  for (const auto& [seen, at] : seen_)
    if (seen == flag) {
      if (at != i_) error(std::string(flag) + " is given twice; give it once");
      return true;
    }
  seen_.emplace_back(flag, i_);
  return true;
}

bool ArgReader::next() {
  if (++i_ >= argc_) return false;
  arg_ = argv_[i_];
  return true;
}

std::string ArgReader::value() {
  if (i_ + 1 >= argc_) error(arg_ + " expects a value");
  return argv_[++i_];
}

int ArgReader::int_value(int lo, int hi) {
  const std::string flag = arg_;
  return parse_int(program_, flag, value(), lo, hi);
}

double ArgReader::double_value(double lo, double hi) {
  const std::string flag = arg_;
  return parse_double(program_, flag, value(), lo, hi);
}

std::pair<std::string, std::string> ArgReader::key_value() {
  const std::string flag = arg_;
  return split_key_value(program_, flag, value());
}

void ArgReader::unknown(std::string_view context) const {
  error("unknown option '" + arg_ + "'" + (context.empty() ? "" : " for " + std::string(context)));
}

int parse_int(std::string_view program, const std::string& what, const std::string& text, int lo, int hi) {
  int v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || p != text.data() + text.size() || v < lo || v > hi)
    usage_error(program, what + " expects an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" +
                             text + "'");
  return v;
}

double parse_double(std::string_view program, const std::string& what, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    char range[96];
    if (std::isinf(hi)) std::snprintf(range, sizeof range, "a number >= %g", lo);
    else std::snprintf(range, sizeof range, "a number in [%g, %g]", lo, hi);
    usage_error(program, what + ": expected " + range + ", got '" + text + "'");
  }
  return v;
}

std::pair<std::string, std::string> split_key_value(std::string_view program, const std::string& what,
                                                    const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) usage_error(program, what + " expects KEY=VALUE, got '" + text + "'");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

bool has_extension(const std::string& path, std::initializer_list<const char*> exts) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* x : exts)
    if (e == x) return true;
  return false;
}

Progress::Progress(std::string program, std::string unit)
    : program_(std::move(program)), unit_(std::move(unit)), tty_(isatty(fileno(stderr)) != 0) {}

void Progress::operator()(int64_t done, int64_t total) { (*this)(unit_, done, total); }

void Progress::operator()(const std::string& stage, int64_t done, int64_t total) {
  if (!tty_ || total <= 0) return;
  const int percent = static_cast<int>(done * 100 / total);
  if (percent == last_ && done != total) return;  // at most 101 updates
  last_ = done == total ? -1 : percent;
  constexpr int kBar = 30;
  const int filled = static_cast<int>(done * kBar / total);
  const std::string bar =
      std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(kBar - filled), '.');
  // \033[K clears what a longer line before left on the terminal.
  std::fprintf(stderr, "\r%s: [%s] %lld/%lld %s\033[K", program_.c_str(), bar.c_str(), static_cast<long long>(done),
               static_cast<long long>(total), stage.c_str());
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace onyx::cli
