// Reading VTK polydata as ParaView and erythro write it: legacy .vtk files (DataFile versions 2.0
// to 5.1, ASCII or BINARY, DATASET POLYDATA) and XML PolyData .vtp files (DataArrays in ascii,
// inline base64 "binary" or appended raw or base64 data, without compression). Only the points
// and the triangles are read; point, cell and field data are skipped. Every error names the file,
// and the line where the text has one.
#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "mesh/io.hpp"
#include "mesh/io_text.hpp"

namespace erythro::mesh {
namespace {

using detail::line_at;
using detail::parse_number;
using detail::Parsed;
using detail::quote;
using detail::str;

// ---------------------------------------------------------------------------------------------
// Value types shared by both formats

enum class Scalar { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64 };

int size_of(Scalar s) {
  switch (s) {
    case Scalar::i8:
    case Scalar::u8:
      return 1;
    case Scalar::i16:
    case Scalar::u16:
      return 2;
    case Scalar::i32:
    case Scalar::u32:
    case Scalar::f32:
      return 4;
    default:
      return 8;
  }
}
bool is_integer(Scalar s) {
  return s != Scalar::f32 && s != Scalar::f64;
}

template <class T>
T load(const char* p, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof b);
  if (swap) std::reverse(b, b + sizeof b);
  T v;
  std::memcpy(&v, b, sizeof v);
  return v;
}

// One binary value as a double (coordinates) or an integer (indices; nullopt if it is not one
// that fits).
double load_double(const char* p, Scalar s, bool swap) {
  switch (s) {
    case Scalar::i8:
      return load<int8_t>(p, swap);
    case Scalar::u8:
      return load<uint8_t>(p, swap);
    case Scalar::i16:
      return load<int16_t>(p, swap);
    case Scalar::u16:
      return load<uint16_t>(p, swap);
    case Scalar::i32:
      return load<int32_t>(p, swap);
    case Scalar::u32:
      return load<uint32_t>(p, swap);
    case Scalar::i64:
      return static_cast<double>(load<int64_t>(p, swap));
    case Scalar::u64:
      return static_cast<double>(load<uint64_t>(p, swap));
    case Scalar::f32:
      return load<float>(p, swap);
    default:
      return load<double>(p, swap);
  }
}
std::optional<int64_t> load_integer(const char* p, Scalar s, bool swap) {
  switch (s) {
    case Scalar::u64: {
      const uint64_t v = load<uint64_t>(p, swap);
      if (v > static_cast<uint64_t>(INT64_MAX)) return std::nullopt;
      return static_cast<int64_t>(v);
    }
    case Scalar::i64:
      return load<int64_t>(p, swap);
    default:
      return static_cast<int64_t>(load_double(p, s, swap));  // exact for 32 bits and below
  }
}

// Values as read: coordinates as doubles, indices as integers.
struct Values {
  std::vector<double> real;
  std::vector<int64_t> integer;
};

// `count` values of type `s` from `bytes` (at least count * size_of(s) of them).
void decode(std::string_view bytes, size_t count, Scalar s, bool swap, bool want_integer,
            Values& out) {
  const int size = size_of(s);
  for (size_t i = 0; i < count; ++i) {
    const char* p = bytes.data() + i * size;
    if (want_integer)
      out.integer.push_back(load_integer(p, s, swap).value_or(-1));
    else
      out.real.push_back(load_double(p, s, swap));
  }
}

// One ascii value; false if the token is not a number of the wanted kind.
bool parse_value(std::string_view tok, bool want_integer, Values& out) {
  if (want_integer) {
    int64_t v = 0;
    if (parse_number(tok, v) != Parsed::ok) return false;
    out.integer.push_back(v);
    return true;
  }
  double v = 0;
  if (parse_number(tok, v) != Parsed::ok) return false;
  out.real.push_back(v);
  return true;
}

// Triangles from VTK's cell arrays (offsets: where each cell ends in `connectivity`).
std::vector<Triangle> triangles_from_cells(const std::vector<int64_t>& offsets,
                                           const std::vector<int64_t>& connectivity,
                                           int num_vertices, const std::string& at) {
  std::vector<Triangle> triangles;
  int64_t begin = 0;
  for (size_t c = 0; c < offsets.size(); ++c) {
    const int64_t end = offsets[c];
    if (end < begin || end > static_cast<int64_t>(connectivity.size()))
      throw Error(at + ": the offset of polygon " + str(c) + ", " + str(end) +
                  ", is out of order or beyond the " + str(connectivity.size()) +
                  " connectivity values");
    if (end - begin != 3)
      throw Error(at + ": polygon " + str(c) + " has " + str(end - begin) +
                  " vertices; only triangles are supported");
    Triangle t;
    for (int k = 0; k < 3; ++k) {
      const int64_t v = connectivity[begin + k];
      if (v < 0 || v >= num_vertices)
        throw Error(at + ": polygon " + str(c) + ": vertex index " + str(v) +
                    " is out of range (there are " + str(num_vertices) +
                    " points, numbered from 0)");
      t[k] = static_cast<int>(v);
    }
    triangles.push_back(t);
    begin = end;
  }
  if (begin != static_cast<int64_t>(connectivity.size()))
    throw Error(at + ": " + str(connectivity.size() - begin) +
                " connectivity values after the last polygon");
  return triangles;
}

void check_points(const std::vector<double>& xyz, const std::string& at) {
  for (size_t i = 0; i < xyz.size(); ++i)
    if (!std::isfinite(xyz[i]))
      throw Error(at + ": point " + str(i / 3) + " has a non-finite coordinate");
}

// ---------------------------------------------------------------------------------------------
// Legacy .vtk

std::optional<Scalar> legacy_type(std::string name) {
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (name == "char" || name == "vtktypeint8") return Scalar::i8;
  if (name == "unsigned_char" || name == "vtktypeuint8") return Scalar::u8;
  if (name == "short" || name == "vtktypeint16") return Scalar::i16;
  if (name == "unsigned_short" || name == "vtktypeuint16") return Scalar::u16;
  // vtkIdType is written as 32-bit int by the legacy writer.
  if (name == "int" || name == "vtkidtype" || name == "vtktypeint32") return Scalar::i32;
  if (name == "unsigned_int" || name == "vtktypeuint32") return Scalar::u32;
  if (name == "long" || name == "vtktypeint64") return Scalar::i64;
  if (name == "unsigned_long" || name == "vtktypeuint64") return Scalar::u64;
  if (name == "float" || name == "vtktypefloat32") return Scalar::f32;
  if (name == "double" || name == "vtktypefloat64") return Scalar::f64;
  return std::nullopt;
}

std::string upper(std::string_view s) {
  std::string u(s);
  for (char& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}

// A legacy file is text lines (keywords and ASCII data) with, in BINARY files, big-endian data
// blocks after some of them.
class Legacy {
 public:
  Legacy(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  // The next line, without its end; blank lines are skipped unless `raw`. False at the end.
  bool line(std::string_view& l, bool raw = false) {
    while (pos_ < text_.size()) {
      mark_ = pos_;
      const size_t end = std::min(text_.find('\n', pos_), text_.size());
      l = text_.substr(pos_, end - pos_);
      pos_ = std::min(end + 1, text_.size());
      while (!l.empty() && (l.back() == '\r' || l.back() == ' ' || l.back() == '\t'))
        l.remove_suffix(1);
      if (raw || l.find_first_not_of(" \t") != std::string_view::npos) return true;
    }
    return false;
  }
  // The tokens of the next non-blank line; false at the end.
  bool tokens(detail::Tokens& tok) {
    tok.clear();
    std::string_view l;
    if (!line(l)) return false;
    for (size_t b = l.find_first_not_of(" \t"); b != std::string_view::npos;) {
      const size_t e = std::min(l.find_first_of(" \t", b), l.size());
      tok.push_back(l.substr(b, e - b));
      b = l.find_first_not_of(" \t", e);
    }
    return true;
  }
  // Whether the next non-blank line starts with `keyword` (case-insensitive); reads nothing.
  bool next_is(std::string_view keyword) {
    const size_t pos = pos_, mark = mark_;
    detail::Tokens tok;
    const bool is = tokens(tok) && upper(tok[0]) == keyword;
    pos_ = pos;
    mark_ = mark;
    return is;
  }

  // `count` values of type `s`: ASCII tokens across lines, or a big-endian binary block.
  void values(size_t count, Scalar s, bool binary, bool want_integer, const std::string& what,
              Values& out) {
    if (binary) {
      const size_t bytes = count * size_of(s);
      if (count > text_.size() || text_.size() - pos_ < bytes)
        fail("the binary data of " + what + " ends before its " + str(count) + " values");
      decode(text_.substr(pos_, bytes), count, s, std::endian::native == std::endian::little,
             want_integer, out);
      pos_ += bytes;
      mark_ = pos_;
      // The block ends its line.
      const size_t end = text_.find('\n', pos_);
      pos_ = end == std::string_view::npos ? text_.size() : end + 1;
      return;
    }
    if (count > text_.size()) fail(str(count) + " values of " + what + " cannot fit the file");
    for (size_t i = 0; i < count; ++i) {
      const size_t b = text_.find_first_not_of(" \t\r\n", pos_);
      if (b == std::string_view::npos)
        fail("the file ends after " + str(i) + " of the " + str(count) + " values of " + what);
      const size_t e = std::min(text_.find_first_of(" \t\r\n", b), text_.size());
      mark_ = b;
      pos_ = e;
      const std::string_view tok = text_.substr(b, e - b);
      if (!parse_value(tok, want_integer, out))
        fail(quote(tok) + " is not " + (want_integer ? "an integer" : "a number") + " (" + what +
             ")");
    }
    // The last value ends its line: more on it would be values the count does not cover.
    const size_t end = std::min(text_.find('\n', pos_), text_.size());
    const std::string_view rest = text_.substr(pos_, end - pos_);
    if (rest.find_first_not_of(" \t\r") != std::string_view::npos)
      fail("more values than the " + str(count) + " of " + what);
    pos_ = std::min(end + 1, text_.size());
  }
  // Skips lines up to and including the next blank one (a METADATA block).
  void skip_block() {
    std::string_view l;
    while (line(l, /*raw=*/true) && !l.empty()) {
    }
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(file_ + ":" + str(line_at(text_, mark_)) + ": " + what);
  }
  int line_number() const { return line_at(text_, mark_); }

 private:
  std::string_view text_;
  const std::string& file_;
  size_t pos_ = 0, mark_ = 0;
};

Scalar checked_type(const Legacy& in, std::string_view name, bool want_integer) {
  const std::optional<Scalar> s = legacy_type(str(name));
  if (!s) in.fail("unknown data type " + quote(name));
  if (want_integer && !is_integer(*s)) in.fail("cell data of type " + quote(name));
  return *s;
}

// A cell block: "KEYWORD n size", then n cells as counts and indices (DataFile < 5), or
// "OFFSETS type" and "CONNECTIVITY type" arrays (5.x, n the offsets' count).
struct Cells {
  std::vector<int64_t> offsets, connectivity;
  int line = 0;
};

Cells read_cells(Legacy& in, const detail::Tokens& tok, bool binary) {
  Cells c;
  c.line = in.line_number();
  if (tok.size() != 3) in.fail("expected '" + str(tok[0]) + " <cells> <size>'");
  long long n = 0, size = 0;
  if (parse_number(tok[1], n) != Parsed::ok || parse_number(tok[2], size) != Parsed::ok || n < 0 ||
      size < 0 || n > INT_MAX || size > INT_MAX)
    in.fail("bad counts in " + quote(str(tok[0]) + " " + str(tok[1]) + " " + str(tok[2])));
  Values v;
  if (in.next_is("OFFSETS")) {
    detail::Tokens t;
    in.tokens(t);
    if (t.size() != 2) in.fail("expected 'OFFSETS <type>'");
    in.values(n, checked_type(in, t[1], true), binary, true, "OFFSETS", v);
    if (!v.integer.empty() && v.integer[0] != 0)
      in.fail("the OFFSETS of " + str(tok[0]) + " must start at 0");
    if (!in.tokens(t) || upper(t[0]) != "CONNECTIVITY" || t.size() != 2)
      in.fail("expected 'CONNECTIVITY <type>' after the offsets");
    Values conn;
    in.values(size, checked_type(in, t[1], true), binary, true, "CONNECTIVITY", conn);
    if (!v.integer.empty()) c.offsets.assign(v.integer.begin() + 1, v.integer.end());
    c.connectivity = std::move(conn.integer);
    return c;
  }
  in.values(size, Scalar::i32, binary, true, str(tok[0]), v);
  for (size_t i = 0; i < v.integer.size();) {
    const int64_t k = v.integer[i];
    if (k < 0 || static_cast<size_t>(k) >= v.integer.size() - i)
      in.fail("cell " + str(c.offsets.size()) + " of " + str(tok[0]) + " has a bad vertex count " +
              str(k));
    c.connectivity.insert(c.connectivity.end(), v.integer.begin() + i + 1,
                          v.integer.begin() + i + 1 + k);
    c.offsets.push_back(static_cast<int64_t>(c.connectivity.size()));
    i += k + 1;
  }
  if (static_cast<long long>(c.offsets.size()) != n)
    in.fail(str(tok[0]) + " declares " + str(n) + " cells; its data hold " + str(c.offsets.size()));
  return c;
}

// "FIELD name n": n arrays, each "name components tuples type" and its values; skipped.
void skip_field(Legacy& in, const detail::Tokens& tok, bool binary) {
  long long n = 0;
  if (tok.size() != 3 || parse_number(tok[2], n) != Parsed::ok || n < 0)
    in.fail("expected 'FIELD <name> <arrays>'");
  for (long long a = 0; a < n; ++a) {
    detail::Tokens t;
    if (!in.tokens(t) || t.size() != 4) in.fail("expected '<name> <components> <tuples> <type>'");
    long long comps = 0, tuples = 0;
    if (parse_number(t[1], comps) != Parsed::ok || parse_number(t[2], tuples) != Parsed::ok ||
        comps < 0 || tuples < 0 || comps > INT_MAX || tuples > INT_MAX)
      in.fail("bad counts in field array " + quote(t[0]));
    const Scalar s = checked_type(in, t[3], false);
    Values ignored;
    in.values(static_cast<size_t>(comps * tuples), s, binary, false, "field array " + str(t[0]),
              ignored);
    if (in.next_is("METADATA")) {
      in.tokens(t);
      in.skip_block();
    }
  }
}

}  // namespace

FaceList read_vtk(const std::string& path) {
  return parse_vtk(detail::read_file(path), path);
}

FaceList parse_vtk(std::string_view text, const std::string& source) {
  Legacy in(text, source);
  std::string_view l;
  if (!in.line(l, true) || l.rfind("# vtk DataFile Version", 0) != 0)
    in.fail("not a legacy VTK file (the first line must be '# vtk DataFile Version x.y')");
  if (!in.line(l, true)) in.fail("the file ends after its first line (expected a title)");
  detail::Tokens tok;
  if (!in.tokens(tok) || tok.size() != 1 || (upper(tok[0]) != "ASCII" && upper(tok[0]) != "BINARY"))
    in.fail("expected ASCII or BINARY on the third line");
  const bool binary = upper(tok[0]) == "BINARY";
  if (!in.tokens(tok) || upper(tok[0]) != "DATASET" || tok.size() != 2)
    in.fail("expected 'DATASET POLYDATA'");
  if (upper(tok[1]) != "POLYDATA")
    in.fail("only POLYDATA is read, not " + str(tok[1]) +
            " (in ParaView: Extract Surface, then save as polydata)");
  Values points;
  bool have_points = false, have_polygons = false;
  Cells polygons;
  int points_line = 0;
  while (in.tokens(tok)) {
    const std::string key = upper(tok[0]);
    if (key == "POINT_DATA" || key == "CELL_DATA") break;  // attributes: not needed
    if (key == "FIELD") {
      skip_field(in, tok, binary);
    } else if (key == "METADATA") {
      in.skip_block();
    } else if (key == "POINTS") {
      long long n = 0;
      if (have_points) in.fail("a second POINTS");
      if (tok.size() != 3 || parse_number(tok[1], n) != Parsed::ok || n < 0 || n > INT_MAX)
        in.fail("expected 'POINTS <count> <type>'");
      points_line = in.line_number();
      in.values(3 * static_cast<size_t>(n), checked_type(in, tok[2], false), binary, false,
                "POINTS", points);
      have_points = true;
    } else if (key == "POLYGONS" || key == "VERTICES" || key == "LINES" ||
               key == "TRIANGLE_STRIPS") {
      if (key == "POLYGONS" && have_polygons) in.fail("a second POLYGONS");
      Cells c = read_cells(in, tok, binary);
      if (key != "POLYGONS" && !c.offsets.empty())
        throw Error(source + ":" + str(c.line) + ": " + key +
                    " cells are not read: a cell membrane is a closed surface of triangles "
                    "(POLYGONS)");
      if (key == "POLYGONS") {
        polygons = std::move(c);
        have_polygons = true;
      }
    } else {
      in.fail("unexpected keyword " + quote(tok[0]) + " in POLYDATA");
    }
  }
  if (!have_points) throw Error(source + ": no POINTS");
  if (!have_polygons) throw Error(source + ": no POLYGONS");
  check_points(points.real, source + ":" + str(points_line));
  FaceList out;
  out.x = detail::to_points(points.real);
  out.triangles =
      triangles_from_cells(polygons.offsets, polygons.connectivity, static_cast<int>(out.x.cols()),
                           source + ":" + str(polygons.line));
  return out;
}

// ---------------------------------------------------------------------------------------------
// XML PolyData .vtp
namespace {

std::optional<Scalar> xml_type(std::string_view name) {
  static constexpr std::pair<std::string_view, Scalar> kTypes[] = {
      {"Int8", Scalar::i8},     {"UInt8", Scalar::u8},   {"Int16", Scalar::i16},
      {"UInt16", Scalar::u16},  {"Int32", Scalar::i32},  {"UInt32", Scalar::u32},
      {"Int64", Scalar::i64},   {"UInt64", Scalar::u64}, {"Float32", Scalar::f32},
      {"Float64", Scalar::f64}, {"Char", Scalar::i8},    {"UChar", Scalar::u8}};
  for (const auto& [n, s] : kTypes)
    if (name == n) return s;
  return std::nullopt;
}

struct Tag {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  bool closing = false, self_closing = false;
  size_t begin = 0, end = 0;  // '<' and one past '>'
  std::optional<std::string> get(std::string_view key) const {
    for (const auto& [k, v] : attributes)
      if (k == key) return v;
    return std::nullopt;
  }
};

// The tags of an XML text, in order; text between them is left to the caller.
class XmlScanner {
 public:
  XmlScanner(std::string_view text, const std::string& file) : text_(text), file_(file) {}
  // The next element tag; declarations, comments and processing instructions are skipped.
  bool next(Tag& tag) {
    for (;;) {
      const size_t lt = text_.find('<', pos_);
      if (lt == std::string_view::npos) return false;
      if (text_.substr(lt, 4) == "<!--") {
        const size_t e = text_.find("-->", lt + 4);
        if (e == std::string_view::npos) fail_at(lt, "a comment that does not end");
        pos_ = e + 3;
        continue;
      }
      if (text_.substr(lt, 2) == "<?" || text_.substr(lt, 2) == "<!") {
        const size_t e = text_.find('>', lt);
        if (e == std::string_view::npos) fail_at(lt, "a declaration that does not end");
        pos_ = e + 1;
        continue;
      }
      parse_tag(lt, tag);
      return true;
    }
  }
  size_t position() const { return pos_; }
  [[noreturn]] void fail_at(size_t pos, const std::string& what) const {
    throw Error(file_ + ":" + str(line_at(text_, pos)) + ": " + what);
  }

 private:
  static bool name_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' ||
           c == '.';
  }
  void skip_space(size_t& p) const {
    while (p < text_.size() && std::isspace(static_cast<unsigned char>(text_[p]))) ++p;
  }
  void parse_tag(size_t lt, Tag& tag) {
    tag = Tag{};
    tag.begin = lt;
    size_t p = lt + 1;
    if (p < text_.size() && text_[p] == '/') {
      tag.closing = true;
      ++p;
    }
    const size_t name_begin = p;
    while (p < text_.size() && name_char(text_[p])) ++p;
    if (p == name_begin) fail_at(lt, "a '<' that starts no tag");
    tag.name = str(text_.substr(name_begin, p - name_begin));
    for (;;) {
      skip_space(p);
      if (p >= text_.size()) fail_at(lt, "the tag <" + tag.name + " does not end");
      if (text_[p] == '>') break;
      if (text_.substr(p, 2) == "/>") {
        tag.self_closing = true;
        ++p;
        break;
      }
      const size_t key_begin = p;
      while (p < text_.size() && name_char(text_[p])) ++p;
      if (p == key_begin)
        fail_at(p, "unexpected " + quote(text_.substr(p, 1)) + " in <" + tag.name);
      std::string key = str(text_.substr(key_begin, p - key_begin));
      skip_space(p);
      if (p >= text_.size() || text_[p] != '=')
        fail_at(p, "attribute " + quote(key) + " of <" + tag.name + "> has no value");
      ++p;
      skip_space(p);
      if (p >= text_.size() || (text_[p] != '"' && text_[p] != '\''))
        fail_at(p, "attribute " + quote(key) + " of <" + tag.name + "> is not quoted");
      const size_t close = text_.find(text_[p], p + 1);
      if (close == std::string_view::npos)
        fail_at(p, "attribute " + quote(key) + " of <" + tag.name + "> does not end");
      tag.attributes.emplace_back(std::move(key), unescape(text_.substr(p + 1, close - p - 1)));
      p = close + 1;
    }
    tag.end = p + 1;
    pos_ = tag.end;
  }
  static std::string unescape(std::string_view v) {
    std::string out;
    for (size_t i = 0; i < v.size(); ++i) {
      if (v[i] != '&') {
        out += v[i];
        continue;
      }
      static constexpr std::pair<std::string_view, char> kEntities[] = {
          {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
      bool found = false;
      for (const auto& [e, c] : kEntities)
        if (v.substr(i, e.size()) == e) {
          out += c;
          i += e.size() - 1;
          found = true;
          break;
        }
      if (!found) out += '&';
    }
    return out;
  }

  std::string_view text_;
  const std::string& file_;
  size_t pos_ = 0;
};

// Base64 from `pos` of `text`, group by group, until `out` holds `needed` bytes. A '=' ends a
// group and the next group starts a new run, so one run or several concatenated ones (VTK's
// header and data encoded separately) decode alike. Whitespace is skipped; anything else ends
// the data. Returns the position after the last group used.
size_t decode_base64(std::string_view text, size_t pos, size_t needed, std::string& out) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  while (out.size() < needed) {
    int group[4], n = 0, pad = 0;
    while (n < 4 && pos < text.size()) {
      const char c = text[pos];
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos;
        continue;
      }
      if (c == '=' && n >= 2) {
        group[n++] = 0;
        ++pad;
        ++pos;
        continue;
      }
      const int v = value(c);
      if (v < 0 || pad > 0) break;
      group[n++] = v;
      ++pos;
    }
    if (n < 4) break;  // the data end (or are malformed): the caller sees too few bytes
    const uint32_t bits = (uint32_t(group[0]) << 18) | (uint32_t(group[1]) << 12) |
                          (uint32_t(group[2]) << 6) | uint32_t(group[3]);
    const char bytes[3] = {char(bits >> 16), char(bits >> 8), char(bits)};
    out.append(bytes, 3 - pad);
  }
  return pos;
}

struct VtpFile {
  bool swap = false;    // the file's byte order is not the machine's
  int header_size = 4;  // UInt32 or UInt64 byte counts before binary data
  bool appended_raw = true;
  size_t appended = std::string_view::npos;  // first byte after the '_' of <AppendedData>
};

struct DataArray {
  std::string section;  // the enclosing element: Points, Polys, ...
  std::string name, format;
  Scalar type = Scalar::f64;
  long long components = 1;
  size_t offset = 0;                    // appended data: from the '_'
  size_t text_begin = 0, text_end = 0;  // the element's text (ascii, binary)
  size_t tag = 0;                       // position of its tag, for messages
};

class VtpReader {
 public:
  VtpReader(std::string_view text, const std::string& file)
      : text_(text), file_(file), xml_(text, file) {}

  FaceList read() {
    scan();
    const DataArray* points = find("Points", "");
    const DataArray* conn = find("Polys", "connectivity");
    const DataArray* offs = find("Polys", "offsets");
    if (!points) throw Error(file_ + ": no <Points> array");
    if (!conn || !offs)
      throw Error(file_ + ": no <Polys> with 'connectivity' and 'offsets' arrays: no triangles");
    if (points->components != 3)
      fail_at(points->tag,
              "the points have " + str(points->components) + " components, expected 3");
    Values xyz = values(*points, 3 * size_t(num_points_), false);
    check_points(xyz.real, file_ + ":" + str(line_at(text_, points->tag)));
    const Values o = values(*offs, size_t(num_polys_), true);
    const Values c =
        values(*conn, o.integer.empty() ? 0 : size_t(std::max<int64_t>(0, o.integer.back())), true);
    FaceList out;
    out.x = detail::to_points(xyz.real);
    out.triangles = triangles_from_cells(o.integer, c.integer, num_points_,
                                         file_ + ":" + str(line_at(text_, offs->tag)));
    return out;
  }

 private:
  [[noreturn]] void fail_at(size_t pos, const std::string& what) const { xml_.fail_at(pos, what); }

  long long count_attribute(const Tag& t, const char* key) const {
    const std::optional<std::string> v = t.get(key);
    long long n = 0;
    if (!v) return 0;
    if (parse_number(std::string_view(*v), n) != Parsed::ok || n < 0 || n > INT_MAX)
      fail_at(t.begin, std::string(key) + " = " + quote(*v) + " is not a count");
    return n;
  }

  void file_tag(const Tag& t) {
    if (t.get("type").value_or("") != "PolyData")
      fail_at(t.begin, "only VTK PolyData files are read, not " +
                           quote(t.get("type").value_or("")) +
                           " (in ParaView: Extract Surface, then save as .vtp)");
    if (auto c = t.get("compressor"); c && !c->empty())
      fail_at(t.begin, "compressed data (" + *c +
                           ") are not supported: save the file uncompressed (ParaView: Data Mode "
                           "ascii or binary, Compressor Type None)");
    const std::string order = t.get("byte_order").value_or("LittleEndian");
    if (order != "LittleEndian" && order != "BigEndian")
      fail_at(t.begin, "unknown byte_order " + quote(order));
    f_.swap = (order == "BigEndian") != (std::endian::native == std::endian::big);
    const std::string header = t.get("header_type").value_or("UInt32");
    if (header != "UInt32" && header != "UInt64")
      fail_at(t.begin, "unknown header_type " + quote(header));
    f_.header_size = header == "UInt64" ? 8 : 4;
  }

  void piece_tag(const Tag& t) {
    if (++pieces_ > 1)
      fail_at(t.begin,
              "a second <Piece>: only single-piece files are read (ParaView: Merge "
              "Blocks first)");
    num_points_ = static_cast<int>(count_attribute(t, "NumberOfPoints"));
    num_polys_ = count_attribute(t, "NumberOfPolys");
    for (const char* other : {"NumberOfVerts", "NumberOfLines", "NumberOfStrips"})
      if (count_attribute(t, other) > 0)
        fail_at(t.begin, std::string(other) +
                             " is not 0: only triangles (Polys) are read, as a cell membrane is "
                             "a closed surface");
  }

  void array_tag(const Tag& t, const std::string& section) {
    DataArray a;
    a.section = section;
    a.tag = t.begin;
    a.name = t.get("Name").value_or("");
    const std::string type = t.get("type").value_or("");
    const std::optional<Scalar> s = xml_type(type);
    if (!s) fail_at(t.begin, "DataArray type " + quote(type) + " is not supported");
    a.type = *s;
    if (auto c = t.get("NumberOfComponents")) {
      if (parse_number(std::string_view(*c), a.components) != Parsed::ok || a.components < 1)
        fail_at(t.begin, "NumberOfComponents = " + quote(*c) + " is not a count");
    }
    a.format = t.get("format").value_or("ascii");
    if (a.format != "ascii" && a.format != "binary" && a.format != "appended")
      fail_at(t.begin, "DataArray format " + quote(a.format) + " is not ascii, binary or appended");
    if (a.format == "appended") {
      const std::string off = t.get("offset").value_or("");
      if (parse_number(std::string_view(off), a.offset) != Parsed::ok)
        fail_at(t.begin, "appended DataArray offset " + quote(off) + " is not a count");
    }
    a.text_begin = a.text_end = t.end;
    arrays_.push_back(a);
    open_array_ = !t.self_closing;
  }

  // One pass over the tags up to <AppendedData> (after which the bytes may be anything).
  void scan() {
    Tag t;
    std::vector<std::string> open;
    bool have_file = false;
    while (xml_.next(t)) {
      if (t.closing) {
        if (t.name == "DataArray" && open_array_) {
          arrays_.back().text_end = t.begin;
          open_array_ = false;
        }
        if (!open.empty() && open.back() == t.name) open.pop_back();
        continue;
      }
      if (open_array_) fail_at(t.begin, "<" + t.name + "> inside a DataArray");
      if (t.name == "VTKFile") {
        file_tag(t);
        have_file = true;
      } else if (!have_file) {
        fail_at(t.begin, "not a VTK XML file (expected <VTKFile type=\"PolyData\">)");
      } else if (t.name == "Piece") {
        piece_tag(t);
      } else if (t.name == "DataArray") {
        array_tag(t, open.empty() ? "" : open.back());
        continue;  // not pushed: its end tag is handled above
      } else if (t.name == "AppendedData") {
        appended_tag(t);
        return;
      }
      if (!t.self_closing) open.push_back(t.name);
    }
    if (!have_file) throw Error(file_ + ": not a VTK XML file (no <VTKFile> element)");
    if (open_array_) throw Error(file_ + ": a DataArray does not end");
  }

  void appended_tag(const Tag& t) {
    const std::string enc = t.get("encoding").value_or("raw");
    if (enc != "raw" && enc != "base64")
      fail_at(t.begin, "AppendedData encoding " + quote(enc) + " is not raw or base64");
    f_.appended_raw = enc == "raw";
    const size_t u = text_.find_first_not_of(" \t\r\n", t.end);
    if (u == std::string_view::npos || text_[u] != '_')
      fail_at(t.begin, "the appended data do not start with '_'");
    f_.appended = u + 1;
  }

  const DataArray* find(const std::string& section, const std::string& name) const {
    for (const DataArray& a : arrays_)
      if (a.section == section && (name.empty() || a.name == name)) return &a;
    return nullptr;
  }

  // The header (the data's byte count) and `count` values of an array.
  Values values(const DataArray& a, size_t count, bool want_integer) const {
    const std::string what = "DataArray " + (a.name.empty() ? "of " + a.section : quote(a.name));
    // Each value takes at least one byte of the file, however encoded.
    if (count > text_.size())
      fail_at(a.tag, what + ": " + str(count) + " values cannot fit the file");
    if (want_integer && !is_integer(a.type))
      fail_at(a.tag, what + " has type Float, expected an integer type");
    Values v;
    if (a.format == "ascii") {
      std::string_view body = text_.substr(a.text_begin, a.text_end - a.text_begin);
      size_t n = 0;
      for (size_t b = body.find_first_not_of(" \t\r\n"); b != std::string_view::npos; ++n) {
        const size_t e = std::min(body.find_first_of(" \t\r\n", b), body.size());
        const std::string_view tok = body.substr(b, e - b);
        if (n >= count)
          fail_at(a.text_begin + b, what + " has more than the " + str(count) + " values expected");
        if (!parse_value(tok, want_integer, v))
          fail_at(a.text_begin + b, quote(tok) + " is not " +
                                        (want_integer ? "an integer" : "a number") + " (" + what +
                                        ")");
        b = body.find_first_not_of(" \t\r\n", e);
      }
      if (n != count) fail_at(a.tag, what + " has " + str(n) + " values, expected " + str(count));
      return v;
    }
    const std::string bytes = binary_bytes(a, what);
    const size_t expected = count * size_of(a.type);
    if (bytes.size() != expected)
      fail_at(a.tag, what + " holds " + str(bytes.size()) + " bytes, expected " + str(expected) +
                         " (" + str(count) + " values of " + str(size_of(a.type)) + " bytes)");
    decode(bytes, count, a.type, f_.swap, want_integer, v);
    return v;
  }

  // The data bytes of a binary or appended array, after its byte-count header.
  std::string binary_bytes(const DataArray& a, const std::string& what) const {
    const size_t h = f_.header_size;
    auto data_size = [&](std::string_view header) {
      return h == 8 ? load<uint64_t>(header.data(), f_.swap)
                    : load<uint32_t>(header.data(), f_.swap);
    };
    if (a.format == "appended" && f_.appended == std::string_view::npos)
      fail_at(a.tag, what + " is appended, but the file has no <AppendedData>");
    const bool raw = a.format == "appended" && f_.appended_raw;
    const size_t start = a.format == "appended" ? f_.appended + a.offset : a.text_begin;
    if (start > text_.size() || (raw && text_.size() - start < h))
      fail_at(a.tag, what + ": its data begin beyond the end of the file");
    if (raw) {
      const uint64_t n = data_size(text_.substr(start, h));
      if (n > text_.size() - start - h)
        fail_at(a.tag, what + " declares " + str(n) + " bytes, beyond the end of the file");
      return std::string(text_.substr(start + h, n));
    }
    std::string out;
    size_t pos = decode_base64(text_, start, h, out);
    if (out.size() < h) fail_at(a.tag, what + ": its base64 data end before their header");
    const uint64_t n = data_size(out);
    if (n > text_.size()) fail_at(a.tag, what + " declares " + str(n) + " bytes, beyond the file");
    decode_base64(text_, pos, h + n, out);
    if (out.size() < h + n)
      fail_at(a.tag, what + ": its base64 data hold fewer than the " + str(n) +
                         " bytes its header declares");
    return out.substr(h, n);
  }

  std::string_view text_;
  const std::string& file_;
  XmlScanner xml_;
  VtpFile f_;
  std::vector<DataArray> arrays_;
  bool open_array_ = false;
  int pieces_ = 0, num_points_ = 0;
  long long num_polys_ = 0;
};

}  // namespace

FaceList read_vtp(const std::string& path) {
  return parse_vtp(detail::read_file(path), path);
}

FaceList parse_vtp(std::string_view text, const std::string& source) {
  return VtpReader(text, source).read();
}

}  // namespace erythro::mesh
