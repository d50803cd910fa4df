#pragma once
// Helpers shared by the mesh readers (io.cpp: OFF, PLY; vtk_io.cpp: VTK; cgal_io.cpp: OBJ, STL):
// whole-file reads, strict number parsing and line-numbered syntax errors. Internal to mesh/.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "base/error.hpp"
#include "mesh/surface.hpp"

namespace erythro::mesh::detail {

using Tokens = std::vector<std::string_view>;

inline std::string str(std::string_view s) {
  return std::string(s);
}
template <class T>
std::string str(T v) {
  return std::to_string(v);
}
// 'text' for messages: bytes outside printable ASCII as \xNN, and at most about 60 characters
// of a long text (then ...), so that a binary file's bytes never reach the terminal raw.
// (Appending, not
// "'" + s: GCC 12 warns falsely on that with -O2.)
inline std::string quote(std::string_view s) {
  constexpr size_t kMax = 60;
  static const char* hex = "0123456789abcdef";
  std::string q(1, '\'');
  size_t i = 0;
  for (; i < s.size() && q.size() <= kMax; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      q += static_cast<char>(c);
    } else {
      q += "\\x";
      q += hex[c >> 4];
      q += hex[c & 15];
    }
  }
  if (i < s.size()) q += "...";
  q += '\'';
  return q;
}

// The whole file at once: meshes are at most a few MB, and one buffer lets the binary readers
// switch from a text header to binary data without a second stream.
inline std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error("cannot open " + path + ": is a directory");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open " + path + ": " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();  // sets failbit on `text` for an empty file, which is not an error here
  if (in.bad()) throw Error("cannot read " + path + ": " + std::strerror(errno));
  return std::move(text).str();
}

inline std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// 1-based number of the line that holds byte `pos` of `text`.
inline int line_at(std::string_view text, size_t pos) {
  pos = std::min(pos, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

// Splits a text into lines of whitespace-separated tokens, skipping blank lines, and remembers
// the 1-based line number so every syntax error can say where it is.
class LineReader {
 public:
  LineReader(std::string_view text, std::string file, bool hash_comments)
      : text_(text), file_(std::move(file)), hash_comments_(hash_comments) {}

  // The tokens of the next non-blank line; false at the end of the text.
  bool next(Tokens& tokens) {
    tokens.clear();
    while (pos_ < text_.size()) {
      const size_t end = std::min(text_.find('\n', pos_), text_.size());
      std::string_view line = text_.substr(pos_, end - pos_);
      pos_ = std::min(end + 1, text_.size());
      ++line_;
      if (hash_comments_) line = line.substr(0, line.find('#'));
      constexpr std::string_view space = " \t\r\v\f";  // \r: files written on Windows
      for (size_t b = line.find_first_not_of(space); b != std::string_view::npos;) {
        const size_t e = std::min(line.find_first_of(space, b), line.size());
        tokens.push_back(line.substr(b, e - b));
        b = line.find_first_not_of(space, e);
      }
      if (!tokens.empty()) return true;
    }
    return false;
  }
  size_t offset() const { return pos_; }  // bytes consumed, i.e. where the next line starts
  [[noreturn]] void fail(const std::string& what) const { fail_at(line_, what); }
  [[noreturn]] void fail_at(int line, const std::string& what) const {
    throw Error(file_ + ":" + str(std::max(line, 1)) + ": " + what);
  }
  int line() const { return line_; }  // of the last line returned by next()

 private:
  std::string_view text_;
  std::string file_;
  bool hash_comments_;
  size_t pos_ = 0;
  int line_ = 0;
};

enum class Parsed { ok, invalid, out_of_range };

// All of `s` as a T (integer or double): "1.5abc" is invalid, unlike with strtod or streams.
// from_chars is locale-independent; it rejects a leading '+', which printf("%+g") writes.
template <class T>
Parsed parse_number(std::string_view s, T& value) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec == std::errc::result_out_of_range) return Parsed::out_of_range;
  return ec == std::errc() && end == s.data() + s.size() ? Parsed::ok : Parsed::invalid;
}

inline Points to_points(const std::vector<double>& xyz) {
  return Eigen::Map<const Points>(xyz.data(), 3, static_cast<Eigen::Index>(xyz.size() / 3));
}

}  // namespace erythro::mesh::detail
