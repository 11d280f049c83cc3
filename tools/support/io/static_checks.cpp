// SPDX-License-Identifier: MIT
// Structural checks run before OpenMesh or Assimp sees a file. Their readers take the counts in
// a header and the indices in a face on trust: a face naming vertex 1000 of an 8-vertex file, or
// a header promising more data than the file holds, reads out of bounds, allocates gigabytes or
// yields silent garbage. These checks walk the bytes once, bounded by the buffer, and name the
// first problem. Where a library reads a file otherwise than its format says (OpenMesh's text
// readers split words differently, its binary readers assume one layout per chunk), the check
// accepts only what both read the same way.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <locale>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "loaders.h"

namespace vertexpipe::io::detail {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

// The separators of the text formats. After textProblem() has passed, these are also exactly
// the characters OpenMesh's readers skip (`istream >>` skips std::isspace, which in the classic
// locale adds only \v and \f, both rejected as control characters).
bool isSeparator(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// A text format holds no control characters but tab, line feed and carriage return. The checks
// below split words the way OpenMesh's readers do only on such text: a NUL, a vertical tab or a
// form feed is a separator to one and part of a word (or a skipped line) to the other, so a
// face the check reads as in range would name another vertex in OpenMesh.
std::string textProblem(std::string_view text, size_t first_line = 1) {
  size_t line = first_line;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte == '\n') {
      ++line;
    } else if ((byte < 0x20 && byte != '\t' && byte != '\r') || byte == 0x7f) {
      static const char kHex[] = "0123456789abcdef";
      return "line " + std::to_string(line) + ": control character 0x" + kHex[byte >> 4] +
             kHex[byte & 15] + " in a text file";
    }
  }
  return {};
}

// Lines of a text buffer, numbered from 1.
class LineReader {
 public:
  LineReader(const char* data, size_t size) : text_(data, size) {}
  bool next(std::string_view* line) {
    if (pos_ >= text_.size()) return false;
    const size_t end = text_.find('\n', pos_);
    const size_t stop = end == std::string_view::npos ? text_.size() : end;
    *line = text_.substr(pos_, stop - pos_);
    pos_ = stop + 1;
    ++number_;
    return true;
  }
  size_t number() const { return number_; }
  size_t offset() const { return pos_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t number_ = 0;
};

bool parseInteger(std::string_view word, long long* out) {
  if (word.empty() || word.size() > 20) return false;
  char buffer[24];
  std::memcpy(buffer, word.data(), word.size());
  buffer[word.size()] = '\0';
  char* end = nullptr;
  *out = std::strtoll(buffer, &end, 10);
  return end == buffer + word.size();
}

// Accepts a number exactly when OpenMesh's text readers will: they read coordinates with
// `istream >> float`, which rejects nan, inf and hex floats and fails on values beyond the float
// range, and a reader that fails mid-file leaves its properties half filled (the OBJ reader then
// writes normals through an empty property). So the word must parse as a float, be consumed
// whole, and be finite; strtod would accept all of those.
bool parseNumber(std::string_view word) {
  if (word.empty() || word.size() > 64) return false;
  std::istringstream stream{std::string(word)};
  stream.imbue(std::locale::classic());
  float value = 0.0f;
  stream >> value;
  if (stream.fail() || !std::isfinite(value)) return false;
  return stream.peek() == std::char_traits<char>::eof();
}

std::string lineMessage(size_t line, const std::string& what) {
  return "line " + std::to_string(line) + ": " + what;
}

// An OBJ index (1-based, or negative counting back from the last element) must name an element
// defined before it.
bool objIndexValid(long long index, size_t defined) {
  const long long n = static_cast<long long>(defined);
  return (index >= 1 && index <= n) || (index < 0 && -index <= n);
}

}  // namespace

std::vector<std::string_view> splitWords(std::string_view s) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && isSeparator(s[i])) ++i;
    const size_t start = i;
    while (i < s.size() && !isSeparator(s[i])) ++i;
    if (i > start) words.push_back(s.substr(start, i - start));
  }
  return words;
}

std::string checkObj(const char* data, size_t size, size_t max_vertices,
                     ObjCornerAttributes* corners) {
  if (std::string problem = textProblem(std::string_view(data, size)); !problem.empty())
    return problem;
  ObjCornerAttributes named;
  LineReader lines(data, size);
  std::string_view line;
  size_t positions = 0, texcoords = 0, normals = 0, faces = 0;
  while (lines.next(&line)) {
    const std::vector<std::string_view> words = splitWords(line);
    if (words.empty() || words[0][0] == '#') continue;
    if (words[0] == "v") {
      if (words.size() < 4)
        return lineMessage(lines.number(), "vertex with fewer than 3 coordinates");
      for (size_t i = 1; i < 4; ++i)
        if (!parseNumber(words[i]))
          return lineMessage(lines.number(),
                             "vertex coordinate '" + std::string(words[i]) + "' is not a number");
      if (++positions > max_vertices)
        return "more than " + std::to_string(max_vertices) + " vertices";
      named.named_normal.push_back(false);
      named.named_texcoord.push_back(false);
    } else if (words[0] == "vt" || words[0] == "vn") {
      const bool is_normal = words[0] == "vn";
      if (words.size() < (is_normal ? 4u : 2u))
        return lineMessage(lines.number(), is_normal ? "normal with fewer than 3 components"
                                                     : "texture coordinate with no components");
      for (size_t i = 1; i < words.size(); ++i)
        if (!parseNumber(words[i]))
          return lineMessage(lines.number(), std::string(words[0]) + " component '" +
                                                 std::string(words[i]) + "' is not a number");
      ++(is_normal ? normals : texcoords);
    } else if (words[0] == "f") {
      if (words.size() < 4) return lineMessage(lines.number(), "face with fewer than 3 vertices");
      for (size_t i = 1; i < words.size(); ++i) {
        // v, v/vt, v//vn or v/vt/vn
        std::string_view corner = words[i];
        const size_t defined[3] = {positions, texcoords, normals};
        const char* kinds[3] = {"vertex", "texture coordinate", "normal"};
        size_t vertex = 0;  // 0-based, once part 0 is read
        for (int part = 0; part < 3; ++part) {
          const size_t slash = corner.find('/');
          const std::string_view field = corner.substr(0, slash);
          if (!field.empty() || part == 0) {
            long long index = 0;
            if (!parseInteger(field, &index))
              return lineMessage(lines.number(),
                                 "face index '" + std::string(words[i]) + "' is not an integer");
            if (!objIndexValid(index, defined[part]))
              return lineMessage(lines.number(), std::string("face ") + kinds[part] + " index " +
                                                     std::to_string(index) + " out of range (" +
                                                     std::to_string(defined[part]) + " defined)");
            if (part == 0) {
              vertex = index > 0 ? static_cast<size_t>(index - 1)
                                 : positions - static_cast<size_t>(-index);
            } else {
              (part == 1 ? named.named_texcoord : named.named_normal)[vertex] = true;
            }
          }
          if (slash == std::string_view::npos) break;
          corner.remove_prefix(slash + 1);
        }
      }
      ++faces;
    }
  }
  if (positions == 0) return "no vertices";
  if (faces == 0) return "no faces";
  if (corners != nullptr) *corners = std::move(named);
  return {};
}

namespace {

// Reads a finite float the way parseNumber accepts it.
float numberValue(std::string_view word) {
  std::istringstream stream{std::string(word)};
  stream.imbue(std::locale::classic());
  float value = 0.0f;
  stream >> value;
  return value;
}

}  // namespace

std::string parseOff(const char* data, size_t size, size_t max_vertices, OffData* out) {
  *out = OffData{};
  if (std::string problem = textProblem(std::string_view(data, size)); !problem.empty())
    return problem;
  LineReader lines(data, size);
  std::string_view line;
  // Meaningful lines only: comments and blank lines are skipped.
  auto nextWords = [&](std::vector<std::string_view>* words) {
    while (lines.next(&line)) {
      const size_t hash = line.find('#');
      *words = splitWords(trim(line.substr(0, hash)));
      if (!words->empty()) return true;
    }
    return false;
  };
  std::vector<std::string_view> words;
  if (!nextWords(&words)) return "empty file";
  // The keyword is [ST][C][N][4][n]OFF: texture coordinates, colour, normal and homogeneous
  // coordinates per vertex, in that order on each vertex line.
  std::string_view keyword = words[0];
  if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF")
    return "missing OFF keyword";
  keyword.remove_suffix(3);
  const auto take = [&keyword](std::string_view part) {
    if (keyword.substr(0, part.size()) != part) return false;
    keyword.remove_prefix(part.size());
    return true;
  };
  const bool has_texcoords = take("ST");
  const bool has_colour = take("C");
  const bool has_normals = take("N");
  const bool homogeneous = take("4");
  if (take("n")) return "nOFF (n-dimensional) is not supported";
  if (!keyword.empty()) return "unknown OFF keyword '" + std::string(words[0]) + "'";
  if (words.size() > 1 && words[1] == "BINARY") return "binary OFF is not supported";
  const size_t fixed = (homogeneous ? 4 : 3) + (has_normals ? 3 : 0) + (has_texcoords ? 2 : 0);

  words.erase(words.begin());
  if (words.empty() && !nextWords(&words)) return "missing vertex and face counts";
  long long vertex_count = 0, face_count = 0, edge_count = 0;
  if (words.size() < 2 || words.size() > 3 || !parseInteger(words[0], &vertex_count) ||
      !parseInteger(words[1], &face_count) ||
      (words.size() == 3 && !parseInteger(words[2], &edge_count)) || vertex_count < 0 ||
      face_count < 0)
    return lineMessage(lines.number(), "expected the vertex, face and edge counts");
  if (static_cast<unsigned long long>(vertex_count) > max_vertices)
    return "header promises " + std::to_string(vertex_count) + " vertices, more than the limit " +
           std::to_string(max_vertices);
  if (vertex_count == 0 || face_count == 0) return "no vertices or no faces";

  // Every vertex and face takes a line of at least 6 bytes, so the file's size bounds what is
  // reserved whatever the header says.
  const size_t vertices = static_cast<size_t>(vertex_count);
  out->positions.reserve(3 * std::min(vertices, size / 6));
  if (has_normals) out->normals.reserve(3 * std::min(vertices, size / 6));
  if (has_texcoords) out->texcoords.reserve(2 * std::min(vertices, size / 6));
  for (size_t v = 0; v < vertices; ++v) {
    if (!nextWords(&words))
      return "file ends after " + std::to_string(v) + " of " + std::to_string(vertex_count) +
             " vertices";
    // A colour is an index or 3 or 4 components; without C the line holds exactly the rest.
    const size_t colour = words.size() - std::min(words.size(), fixed);
    if (words.size() < fixed || (!has_colour && colour != 0) ||
        (has_colour && colour != 1 && colour != 3 && colour != 4))
      return lineMessage(lines.number(), "vertex has " + std::to_string(words.size()) +
                                             " values, expected " + std::to_string(fixed) +
                                             (has_colour ? " and a colour of 1, 3 or 4" : ""));
    for (const std::string_view w : words)
      if (!parseNumber(w))
        return lineMessage(lines.number(), "'" + std::string(w) + "' is not a number");
    size_t w = 0;
    float position[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    for (size_t c = 0; c < (homogeneous ? 4u : 3u); ++c) position[c] = numberValue(words[w++]);
    for (size_t c = 0; c < 3; ++c) {
      const float coordinate = position[c] / position[3];
      if (!std::isfinite(coordinate))
        return lineMessage(lines.number(), "homogeneous coordinate w = " + std::string(words[3]) +
                                               " gives no point");
      out->positions.push_back(coordinate);
    }
    if (has_normals)
      for (size_t c = 0; c < 3; ++c) out->normals.push_back(numberValue(words[w++]));
    w += colour;
    if (has_texcoords)
      for (size_t c = 0; c < 2; ++c) out->texcoords.push_back(numberValue(words[w++]));
  }
  for (long long f = 0; f < face_count; ++f) {
    if (!nextWords(&words))
      return "file ends after " + std::to_string(f) + " of " + std::to_string(face_count) +
             " faces";
    // n, the n vertex indices, then an optional colour (an index, or 3 or 4 components).
    long long corners = 0;
    if (!parseInteger(words[0], &corners) || corners < 3 ||
        static_cast<unsigned long long>(corners) >= words.size() ||
        words.size() - 1 - static_cast<size_t>(corners) > 4)
      return lineMessage(lines.number(), "bad face vertex count");
    out->face_sizes.push_back(static_cast<uint32_t>(corners));
    for (size_t c = 1; c <= static_cast<size_t>(corners); ++c) {
      long long index = 0;
      if (!parseInteger(words[c], &index) || index < 0 || index >= vertex_count)
        return lineMessage(lines.number(), "face index '" + std::string(words[c]) +
                                               "' out of range (" + std::to_string(vertex_count) +
                                               " vertices)");
      out->face_indices.push_back(static_cast<uint32_t>(index));
    }
  }
  return {};
}

namespace {

struct PlyProperty {
  std::string name;
  int size = 0;        // bytes of the value (scalar) or of each list item
  int count_size = 0;  // list: bytes of the count, 0 for a scalar
  bool is_float = false;
  bool is_signed = false;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

bool plyType(std::string_view type, int* size, bool* is_float, bool* is_signed) {
  struct Entry {
    const char* name;
    int size;
    bool is_float, is_signed;
  };
  static const Entry kTypes[] = {
      {"char", 1, false, true},    {"int8", 1, false, true},    {"uchar", 1, false, false},
      {"uint8", 1, false, false},  {"short", 2, false, true},   {"int16", 2, false, true},
      {"ushort", 2, false, false}, {"uint16", 2, false, false}, {"int", 4, false, true},
      {"int32", 4, false, true},   {"uint", 4, false, false},   {"uint32", 4, false, false},
      {"float", 4, true, true},    {"float32", 4, true, true},  {"double", 8, true, true},
      {"float64", 8, true, true},
  };
  for (const Entry& e : kTypes) {
    if (type == e.name) {
      *size = e.size;
      *is_float = e.is_float;
      *is_signed = e.is_signed;
      return true;
    }
  }
  return false;
}

// Reads one binary integer of `size` bytes; false for float types (a list count or index
// stored as float is not something OpenMesh reads either).
int64_t readBinaryInteger(const unsigned char* p, int size, bool is_signed, bool big_endian) {
  uint64_t v = 0;
  for (int i = 0; i < size; ++i) {
    const int byte = big_endian ? i : size - 1 - i;
    v = (v << 8) | p[byte];
  }
  if (is_signed && size < 8 && (v >> (size * 8 - 1)) != 0) v |= ~uint64_t{0} << (size * 8);
  return static_cast<int64_t>(v);
}

bool isVertexIndexList(const PlyElement& element, const PlyProperty& property) {
  return element.name == "face" &&
         (property.name == "vertex_indices" || property.name == "vertex_index");
}

}  // namespace

namespace {

// How OpenMesh's PLY reader reads a property (PLYReader::can_u_read maps names to these).
enum class PlyRole {
  kSkipped,        // read into nothing: one value of the declared type
  kFloat,          // a vertex coordinate, normal or texture coordinate: read as float or double
  kColour,         // read as a float (float32) or as an integer (any integer type)
  kInteger,        // the face's texnumber: read as an integer
  kVertexIndices,  // the face's list of vertex indices
  kTexcoordList,   // the face's list of texture coordinates: skipped as one list
};

PlyRole plyRole(const std::string& element, const std::string& property, bool is_list) {
  if (element == "face" && is_list) {
    if (property == "vertex_indices" || property == "vertex_index") return PlyRole::kVertexIndices;
    if (property == "texcoord") return PlyRole::kTexcoordList;
  }
  if (is_list) return PlyRole::kSkipped;
  static const char* const kVertexFloats[] = {"x", "y", "z", "nx", "ny", "nz", "u", "v", "s", "t"};
  static const char* const kVertexColours[] = {
      "red", "green", "blue", "alpha", "diffuse_red", "diffuse_green", "diffuse_blue"};
  static const char* const kFaceColours[] = {"red", "green", "blue", "alpha"};
  const auto named = [&property](const auto& names) {
    for (const char* n : names)
      if (property == n) return true;
    return false;
  };
  if (element == "vertex" && named(kVertexFloats)) return PlyRole::kFloat;
  if (element == "vertex" && named(kVertexColours)) return PlyRole::kColour;
  if (element == "face" && named(kFaceColours)) return PlyRole::kColour;
  if (element == "face" && property == "texnumber") return PlyRole::kInteger;
  return PlyRole::kSkipped;
}

// Why OpenMesh would read the property otherwise than the format says, or empty. Its binary
// reader consumes nothing for a value whose type its reading function does not handle (a float
// read of an integer type, an integer read of a float type), its skip of any list but the face's
// two reads one value, and it drops face properties declared before the vertex indices; each
// shifts every later read, so a list count comes from anywhere in the file.
std::string plyPropertyProblem(const PlyElement& element, const PlyProperty& p,
                               const std::string& type, const std::string& count_type) {
  const std::string what = "property '" + p.name + "' of element '" + element.name + "'";
  const bool is_list = p.count_size != 0;
  switch (plyRole(element.name, p.name, is_list)) {
    case PlyRole::kSkipped:
      if (is_list)
        return what + ": OpenMesh reads lists only as the face's vertex_indices or texcoord";
      return {};
    case PlyRole::kFloat:
      if (!p.is_float)
        return what + " is '" + type + "', OpenMesh reads it only as float or double";
      return {};
    case PlyRole::kColour:
      if (p.is_float && p.size != 4)
        return what + " is '" + type + "', OpenMesh reads a colour only as float or an integer";
      return {};
    case PlyRole::kInteger:
      if (p.is_float) return what + " is '" + type + "', OpenMesh reads it only as an integer";
      return {};
    case PlyRole::kVertexIndices:
      if (!element.properties.empty())
        return what + ": OpenMesh drops the face properties declared before the vertex indices";
      if (p.is_float) return what + " has '" + type + "' indices, integers are needed";
      [[fallthrough]];
    case PlyRole::kTexcoordList:
      if (count_type != "uchar" && count_type != "uint8" && count_type != "uint16" &&
          count_type != "int")
        return what + ": OpenMesh reads no list count of type '" + count_type + "'";
      return {};
  }
  return {};
}

// An ASCII value of an integer property: an integer that fits the declared type.
bool plyIntegerFits(std::string_view word, int size, bool is_signed) {
  long long value = 0;
  if (!parseInteger(word, &value)) return false;
  const int bits = 8 * size;
  if (is_signed) return value >= -(1ll << (bits - 1)) && value < (1ll << (bits - 1));
  return value >= 0 && static_cast<unsigned long long>(value) < (1ull << bits);
}

}  // namespace

std::string checkPly(const char* data, size_t size, size_t max_vertices) {
  LineReader lines(data, size);
  std::string_view line;
  if (!lines.next(&line) || trim(line) != "ply") return "missing 'ply' magic";
  // The header is walked line by line, but OpenMesh reads it as a stream of words (a comment
  // to the end of its line): lines of exactly the expected words make the two readings agree.
  enum { kAscii, kLittle, kBig } format = kAscii;
  bool have_format = false, ended = false;
  std::vector<PlyElement> elements;
  // OpenMesh finds binary data 12 bytes ("\n" "end_header" "\n", or 14 with "\r\n") after where
  // it stood before reading end_header: the end of the previous line's last word, or of a
  // comment line.
  size_t before_end_header = 0;
  while (lines.next(&line)) {
    if (std::string problem = textProblem(line, lines.number()); !problem.empty()) return problem;
    const std::vector<std::string_view> words = splitWords(line);
    if (words.empty()) continue;
    const size_t words_end = static_cast<size_t>(words.back().data() + words.back().size() - data);
    if (!have_format) {
      // OpenMesh takes the three words after the magic line as the format line.
      if (words[0] != "format" || words.size() != 3)
        return lineMessage(lines.number(), "the format line must follow the 'ply' line");
      // OpenMesh's PLYReader::can_u_read loops forever on a version it cannot read as a
      // number; 1.0 is the only version the format has.
      if (words[2] != "1.0")
        return lineMessage(lines.number(),
                           "unsupported PLY version '" + std::string(words[2]) + "'");
      if (words[1] == "ascii") {
        format = kAscii;
      } else if (words[1] == "binary_little_endian") {
        format = kLittle;
      } else if (words[1] == "binary_big_endian") {
        format = kBig;
      } else {
        return lineMessage(lines.number(), "unknown format '" + std::string(words[1]) + "'");
      }
      have_format = true;
      before_end_header = words_end;
      continue;
    }
    if (words[0] == "end_header") {
      if (words.size() != 1) return lineMessage(lines.number(), "words after end_header");
      ended = true;
      break;
    }
    if (words[0] == "comment") {
      before_end_header = std::min(size, lines.offset());
      continue;
    }
    before_end_header = words_end;
    if (words[0] == "obj_info") {
      // OpenMesh reads each word of an obj_info line as a header keyword.
      for (size_t i = 1; i < words.size(); ++i)
        if (words[i] == "comment" || words[i] == "element" || words[i] == "property" ||
            words[i] == "end_header")
          return lineMessage(lines.number(),
                             "obj_info holds the header keyword '" + std::string(words[i]) + "'");
    } else if (words[0] == "element") {
      long long count = 0;
      // OpenMesh reads the count as an unsigned int; one that does not fit stops its stream
      // and its header loop never ends.
      if (words.size() != 3 || !parseInteger(words[2], &count) || count < 0 || count > 0xffffffffll)
        return lineMessage(lines.number(), "bad element line");
      for (const PlyElement& e : elements)
        if (e.name == words[1] && (e.name == "vertex" || e.name == "face"))
          return lineMessage(lines.number(), "second '" + e.name + "' element");
      elements.push_back({std::string(words[1]), static_cast<uint64_t>(count), {}});
    } else if (words[0] == "property") {
      if (elements.empty()) return lineMessage(lines.number(), "property before any element");
      PlyProperty p;
      bool ok = false;
      std::string type, count_type;
      if (words.size() == 5 && words[1] == "list") {
        bool count_float = false, count_signed = false;
        ok = plyType(words[2], &p.count_size, &count_float, &count_signed) && !count_float &&
             plyType(words[3], &p.size, &p.is_float, &p.is_signed);
        count_type = std::string(words[2]);
        type = std::string(words[3]);
        p.name = std::string(words[4]);
      } else if (words.size() == 3) {
        ok = plyType(words[1], &p.size, &p.is_float, &p.is_signed);
        type = std::string(words[1]);
        p.name = std::string(words[2]);
      }
      if (!ok) return lineMessage(lines.number(), "bad property line");
      if (std::string problem = plyPropertyProblem(elements.back(), p, type, count_type);
          !problem.empty())
        return lineMessage(lines.number(), problem);
      elements.back().properties.push_back(p);
    } else {
      return lineMessage(lines.number(), "unknown header keyword '" + std::string(words[0]) + "'");
    }
  }
  if (!have_format) return "header has no format line";
  if (!ended) return "header has no end_header";
  const size_t body = std::min(size, lines.offset());
  if (format != kAscii) {
    const bool crlf = size - before_end_header >= 2 && data[before_end_header] == '\r' &&
                      data[before_end_header + 1] == '\n';
    const size_t openmesh_body = before_end_header + (crlf ? 14 : 12);
    if (openmesh_body != body)
      return "binary data starts at byte " + std::to_string(body) +
             ", OpenMesh would read it from byte " + std::to_string(openmesh_body) +
             " (end_header must be alone on the line after the last header line)";
  } else if (std::string problem =
                 textProblem(std::string_view(data + body, size - body), lines.number() + 1);
             !problem.empty()) {
    // The header is text in every format (checked above), the body only in ASCII PLY.
    return problem;
  }
  const PlyElement* vertex = nullptr;
  for (const PlyElement& e : elements) {
    // OpenMesh loops over the items of an element however few properties it has.
    if (e.count > 0 && e.properties.empty())
      return "element '" + e.name + "' has " + std::to_string(e.count) + " items and no properties";
    if (e.name == "vertex") vertex = &e;
  }
  if (vertex == nullptr || vertex->count == 0) return "no vertices";
  for (const char* axis : {"x", "y", "z"}) {
    size_t found = 0;
    for (const PlyProperty& p : vertex->properties) found += p.name == axis ? 1 : 0;
    if (found != 1)
      return "the vertex element needs one '" + std::string(axis) + "' property, it has " +
             std::to_string(found);
  }
  const uint64_t vertex_count = vertex->count;
  if (vertex_count > max_vertices)
    return "header promises " + std::to_string(vertex_count) + " vertices, more than the limit " +
           std::to_string(max_vertices);

  const auto end_message = [](const PlyElement& e, uint64_t i) {
    return "file ends in " + e.name + " " + std::to_string(i) + " of " + std::to_string(e.count);
  };
  const auto index_message = [vertex_count](const PlyElement& e, uint64_t i, long long index) {
    return e.name + " " + std::to_string(i) + ": vertex index " + std::to_string(index) +
           " out of range (" + std::to_string(vertex_count) + " vertices)";
  };
  if (format == kAscii) {
    const std::vector<std::string_view> words =
        splitWords(std::string_view(data + body, size - body));
    size_t w = 0;
    for (const PlyElement& e : elements) {
      for (uint64_t i = 0; i < e.count; ++i) {
        for (const PlyProperty& p : e.properties) {
          long long items = 1;
          if (p.count_size != 0) {
            if (w >= words.size()) return end_message(e, i);
            if (!plyIntegerFits(words[w], p.count_size, false) || !parseInteger(words[w++], &items))
              return e.name + " " + std::to_string(i) + ": bad list count";
          }
          for (long long k = 0; k < items; ++k) {
            if (w >= words.size()) return end_message(e, i);
            const std::string_view value = words[w++];
            if (!parseNumber(value))
              return e.name + " " + std::to_string(i) + ": '" + std::string(value) +
                     "' is not a number";
            long long index = 0;
            if (isVertexIndexList(e, p) && (!parseInteger(value, &index) || index < 0 ||
                                            static_cast<uint64_t>(index) >= vertex_count))
              return index_message(e, i, index);
            // OpenMesh reads an integer property with `>> int`: "0.5" leaves ".5" for the next
            // read, and a value out of range stops the stream.
            if (!p.is_float && !plyIntegerFits(value, p.size, p.is_signed))
              return e.name + " " + std::to_string(i) + ": '" + std::string(value) +
                     "' does not fit property '" + p.name + "'";
          }
        }
      }
    }
    return {};
  }
  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  size_t pos = body;
  const bool big = format == kBig;
  for (const PlyElement& e : elements) {
    for (uint64_t i = 0; i < e.count; ++i) {
      for (const PlyProperty& p : e.properties) {
        uint64_t items = 1;
        if (p.count_size != 0) {
          if (size - pos < static_cast<size_t>(p.count_size)) return end_message(e, i);
          const int64_t n = readBinaryInteger(bytes + pos, p.count_size, false, big);
          pos += static_cast<size_t>(p.count_size);
          items = static_cast<uint64_t>(n);
        }
        if (items > (size - pos) / static_cast<size_t>(p.size)) return end_message(e, i);
        if (isVertexIndexList(e, p)) {
          for (uint64_t k = 0; k < items; ++k) {
            const int64_t index = readBinaryInteger(bytes + pos + k * static_cast<size_t>(p.size),
                                                    p.size, p.is_signed, big);
            if (index < 0 || static_cast<uint64_t>(index) >= vertex_count)
              return index_message(e, i, static_cast<long long>(index));
          }
        }
        pos += static_cast<size_t>(items) * static_cast<size_t>(p.size);
      }
    }
  }
  return {};
}

std::string checkStl(const char* data, size_t size, size_t max_vertices, bool* binary) {
  // Binary: an 80-byte header, a uint32 triangle count, 50 bytes per triangle. The size decides,
  // since binary headers often begin with "solid" too.
  if (size >= 84) {
    uint32_t triangles = 0;
    std::memcpy(&triangles, data + 80, 4);  // little-endian by the format; so is x86
    if (size == 84 + uint64_t{50} * triangles) {
      *binary = true;
      if (triangles == 0) return "no triangles";
      if (uint64_t{3} * triangles > max_vertices) return "too many triangles";
      return {};
    }
  }
  *binary = false;
  const std::string_view text(data, size);
  const size_t start = text.find_first_not_of(" \t\r\n");
  if (start == std::string_view::npos || text.compare(start, 5, "solid") != 0) {
    if (size >= 84) {
      uint32_t triangles = 0;
      std::memcpy(&triangles, data + 80, 4);
      return "binary STL of " + std::to_string(triangles) + " triangles needs " +
             std::to_string(84 + uint64_t{50} * triangles) + " bytes, the file has " +
             std::to_string(size);
    }
    return "neither ASCII STL ('solid') nor a complete binary STL";
  }
  if (std::string problem = textProblem(text); !problem.empty()) return problem;
  const std::vector<std::string_view> words = splitWords(text);
  size_t vertices = 0, facets = 0;
  for (size_t i = 0; i < words.size(); ++i) {
    if (words[i] == "vertex") {
      if (i + 3 >= words.size() || !parseNumber(words[i + 1]) || !parseNumber(words[i + 2]) ||
          !parseNumber(words[i + 3]))
        return "vertex " + std::to_string(vertices) + " needs 3 numbers";
      if (++vertices > max_vertices) return "too many vertices";
    } else if (words[i] == "endfacet") {
      if (vertices != 3 * ++facets)
        return "facet " + std::to_string(facets - 1) + " does not have 3 vertices";
    }
  }
  if (facets == 0) return "no facets";
  if (vertices != 3 * facets) return "the last facet is not closed";
  return {};
}

namespace {

// The OM chunk header, a little-endian uint16 of bit fields (OpenMesh's OMFormat.hh).
struct OmChunk {
  bool named = false;
  unsigned entity = 0, type = 0, dim = 0, bits = 0;
  bool is_float = false, is_signed = false;
};

OmChunk decodeOmChunk(uint16_t header) {
  OmChunk c;
  c.named = ((header >> 1) & 1) != 0;
  c.entity = (header >> 2) & 7;
  c.type = (header >> 5) & 15;
  c.is_signed = ((header >> 9) & 1) != 0;
  c.is_float = ((header >> 10) & 1) != 0;
  c.dim = ((header >> 11) & 7) + 1;
  c.bits = (header >> 14) & 3;
  return c;
}

constexpr unsigned kOmEntityVertex = 0, kOmEntityFace = 2, kOmEntityHalfedge = 6,
                   kOmEntitySentinel = 7;
constexpr unsigned kOmTypePos = 0, kOmTypeNormal = 1, kOmTypeTexcoord = 2, kOmTypeColor = 4,
                   kOmTypeCustom = 6, kOmTypeTopology = 7;

}  // namespace

std::string checkOm(const char* data, size_t size, size_t max_vertices) {
  // OpenMesh's own binary format: 'O' 'M', the mesh kind, a version byte, then the vertex, face
  // and edge counts as uint32, then chunks up to a sentinel. OpenMesh's reader trusts all of it:
  // it reads each chunk kind with one fixed layout whatever the chunk header says (asserting on
  // the dimension), writes vertex and face properties by index into arrays only the position
  // and face topology chunks create, and indexes with the topology's handles unchecked. So only
  // the chunks it reads as declared are accepted, each once, after the chunk that creates its
  // elements, and every handle is checked against its count.
  if (size < 16 || data[0] != 'O' || data[1] != 'M') return "missing 'OM' magic";
  if (data[2] != 'T' && data[2] != 'Q' && data[2] != 'P')
    return "unknown OM mesh kind '" + std::string(1, data[2]) + "'";
  const unsigned version = static_cast<unsigned char>(data[3]);
  // Version 2.x stores the halfedge topology walked below; 1.x stored faces as vertex lists.
  // OpenMesh 9 writes 2.2; 2.1 and 2.2 differ only in custom chunks, which are refused.
  if ((version >> 5) != 2 || (version & 31) > 2)
    return "unsupported OM version " + std::to_string(version >> 5) + "." +
           std::to_string(version & 31);
  uint32_t counts[3];
  std::memcpy(counts, data + 4, sizeof(counts));
  const uint64_t vertices = counts[0], faces = counts[1], edges = counts[2];
  if (vertices == 0 || faces == 0) return "no vertices or no faces";
  if (vertices > max_vertices) return "too many vertices";
  // Every edge borders a face, so a count beyond 3 per face is corrupt.
  if (edges > 3 * faces)
    return std::to_string(edges) + " edges for " + std::to_string(faces) + " faces";
  // Each vertex needs at least its 12-byte position; each face 3 indices of at least 1 byte.
  if ((uint64_t{12} * vertices + uint64_t{3} * faces) > size)
    return "file too short for " + std::to_string(vertices) + " vertices and " +
           std::to_string(faces) + " faces";

  // What each (entity, type) must look like, and which chunk must come before it.
  struct Layout {
    unsigned entity, type;
    unsigned dim;
    bool is_float;
    unsigned bits_mask;  // allowed values of the 2-bit size code
    int requires;        // index of the layout that must precede, or -1
    const char* what;
  };
  // Size codes: floats 0 = 32 bit, 1 = 64 bit; integers 0..2 = 8, 16, 32 bit (64 bit would be
  // truncated into OpenMesh's int handles). Colours are read as three bytes.
  static const Layout kLayouts[] = {
      {kOmEntityVertex, kOmTypePos, 3, true, 0b11, -1, "vertex positions"},
      {kOmEntityVertex, kOmTypeNormal, 3, true, 0b11, 0, "vertex normals"},
      {kOmEntityVertex, kOmTypeTexcoord, 2, true, 0b01, 0, "vertex texture coordinates"},
      {kOmEntityVertex, kOmTypeColor, 3, false, 0b01, 0, "vertex colours"},
      {kOmEntityVertex, kOmTypeTopology, 1, false, 0b111, 0, "vertex halfedges"},
      {kOmEntityFace, kOmTypeTopology, 1, false, 0b111, -1, "face halfedges"},
      {kOmEntityFace, kOmTypeNormal, 3, true, 0b11, 5, "face normals"},
      {kOmEntityFace, kOmTypeColor, 3, false, 0b01, 5, "face colours"},
      {kOmEntityHalfedge, kOmTypeTopology, 3, false, 0b111, -1, "halfedge topology"},
      {kOmEntityHalfedge, kOmTypeTexcoord, 2, true, 0b01, 8, "halfedge texture coordinates"},
  };
  constexpr size_t kLayoutCount = sizeof(kLayouts) / sizeof(kLayouts[0]);
  bool seen[kLayoutCount] = {};

  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  size_t pos = 16;
  while (true) {
    if (size - pos < 2) return "chunk list ends without its sentinel";
    const OmChunk chunk =
        decodeOmChunk(static_cast<uint16_t>(bytes[pos] | (unsigned{bytes[pos + 1]} << 8)));
    const std::string where = "chunk at byte " + std::to_string(pos);
    pos += 2;
    if (chunk.entity == kOmEntitySentinel) break;
    // Named and custom chunks carry sizes of their own and nothing vertexpipe reads.
    if (chunk.named || chunk.type == kOmTypeCustom)
      return where + ": named or custom properties are not supported";
    size_t layout = kLayoutCount;
    for (size_t l = 0; l < kLayoutCount; ++l)
      if (kLayouts[l].entity == chunk.entity && kLayouts[l].type == chunk.type) layout = l;
    if (layout == kLayoutCount)
      return where + ": unsupported chunk (entity " + std::to_string(chunk.entity) + ", type " +
             std::to_string(chunk.type) + ")";
    const Layout& expected = kLayouts[layout];
    const bool topology = chunk.type == kOmTypeTopology;
    if (chunk.dim != expected.dim || (!topology && chunk.is_float != expected.is_float) ||
        ((expected.bits_mask >> chunk.bits) & 1) == 0)
      return where + ": " + expected.what + " stored as " + std::to_string(chunk.dim) + " x " +
             (chunk.is_float ? "float" : "integer") + " code " + std::to_string(chunk.bits) +
             ", which OpenMesh does not read";
    if (seen[layout]) return where + ": second chunk of " + expected.what;
    if (expected.requires >= 0 && !seen[expected.requires])
      return where + ": " + expected.what + " before the " + kLayouts[expected.requires].what;
    seen[layout] = true;

    uint64_t elements = 0;
    switch (chunk.entity) {
      case kOmEntityVertex:
        elements = vertices;
        break;
      case kOmEntityFace:
        elements = faces;
        break;
      default:
        elements = 2 * edges;
        break;  // halfedges
    }
    const uint64_t scalar =
        expected.is_float ? (uint64_t{4} << chunk.bits) : (uint64_t{1} << chunk.bits);
    const uint64_t chunk_bytes = elements * chunk.dim * scalar;
    if (chunk_bytes > size - pos) return where + ": file too short for its data";
    if (topology) {
      // Per halfedge: next halfedge, target vertex, face (-1 on the boundary); per vertex: an
      // outgoing halfedge (-1 if isolated); per face: one of its halfedges.
      struct Limit {
        uint64_t count;
        bool may_be_invalid;
        const char* what;
      };
      Limit limits[3] = {};
      size_t limit_count = 1;
      if (chunk.entity == kOmEntityHalfedge) {
        limits[0] = {2 * edges, false, "next halfedge"};
        limits[1] = {vertices, false, "target vertex"};
        limits[2] = {faces, true, "face"};
        limit_count = 3;
      } else if (chunk.entity == kOmEntityVertex) {
        limits[0] = {2 * edges, true, "vertex halfedge"};
      } else {
        limits[0] = {2 * edges, false, "face halfedge"};
      }
      const int width = static_cast<int>(scalar);
      // OpenMesh's circulators walk `next` (and next of opposite) until they come back to where
      // they started; that ends only if `next` is a permutation of the halfedges, so a handle in
      // range but pointed at twice would hang the loader. Count how often each is pointed at.
      std::vector<uint8_t> pointed_at(chunk.entity == kOmEntityHalfedge ? elements : 0, 0);
      for (uint64_t e = 0; e < elements; ++e) {
        for (size_t k = 0; k < limit_count; ++k) {
          // OpenMesh reads handles into an int, sign-extended whatever the chunk says.
          const int64_t handle =
              readBinaryInteger(bytes + pos + (e * limit_count + k) * scalar, width, true, false);
          const bool valid = (handle >= 0 && static_cast<uint64_t>(handle) < limits[k].count) ||
                             (handle == -1 && limits[k].may_be_invalid);
          if (!valid)
            return where + ": " + limits[k].what + " handle " + std::to_string(handle) +
                   " of element " + std::to_string(e) + " out of range (" +
                   std::to_string(limits[k].count) + ")";
          if (k == 0 && !pointed_at.empty() && pointed_at[static_cast<size_t>(handle)]++ != 0)
            return where + ": halfedge " + std::to_string(handle) +
                   " is the next of two halfedges (element " + std::to_string(e) + ")";
        }
      }
    }
    pos += static_cast<size_t>(chunk_bytes);
  }
  // The mesh exists only when its positions and its three topology chunks do.
  for (const size_t required : {size_t{0}, size_t{4}, size_t{5}, size_t{8}})
    if (!seen[required]) return std::string("no chunk of ") + kLayouts[required].what;
  return {};
}

std::string checkGlb(const char* data, size_t size) {
  // Binary glTF: magic "glTF", version, total length, then chunks of (uint32 length, uint32
  // type, data). Assimp allocates a chunk's length before reading it, so a length field of 4 GB
  // in a 6 kB file is an out-of-memory abort; every length is bounded by the bytes present.
  if (size < 12 || std::memcmp(data, "glTF", 4) != 0) return "missing 'glTF' magic";
  uint32_t version = 0, total = 0;
  std::memcpy(&version, data + 4, 4);  // little-endian by the format; so is x86
  std::memcpy(&total, data + 8, 4);
  if (version != 2) return "unsupported binary glTF version " + std::to_string(version);
  if (total > size)
    return "header gives a length of " + std::to_string(total) + " bytes, the file has " +
           std::to_string(size);
  // The walk below keeps pos <= total, which needs the header itself inside the length.
  if (total < 12) return "header gives a length of " + std::to_string(total) + " bytes";
  size_t pos = 12;
  for (int chunk = 0; total - pos >= 8; ++chunk) {
    uint32_t length = 0;
    std::memcpy(&length, data + pos, 4);
    pos += 8;
    if (length > total - pos)
      return "chunk " + std::to_string(chunk) + " gives a length of " + std::to_string(length) +
             " bytes, " + std::to_string(total - pos) + " remain";
    pos += length;
  }
  if (pos == 12) return "no JSON chunk";
  return {};
}

namespace {

// ---- glTF 2.0 (.gltf, and the JSON chunk of .glb) ----
//
// Assimp 5.2's glTF 2.0 importer follows every reference of the document unchecked: a skin
// without inverseBindMatrices (optional by the specification) is a null dereference, an
// animation output shorter than its input is read past its end, a triangle strip of fewer than
// 3 vertices allocates 2^64 faces, a node cycle recurses without end. The document is checked
// here against the specification's structure (every index in range and of the right kind, every
// accessor inside its buffer view, every view inside its buffer, every buffer backed by data),
// plus the few valid things Assimp 5.2 cannot read, each named in its message. Buffer data is
// read only where Assimp follows a value in it unchecked: the indices of line loops.

using Json = nlohmann::json;

// glTF is shallow (a dozen levels with extras); a deeper document only exercises recursion.
constexpr int kGltfMaxDepth = 64;
// Assimp keeps names in aiString (1024 bytes) and appends "-<primitive>" to a mesh's name
// without checking that it fits.
constexpr size_t kGltfMaxName = 1000;
// Node hierarchies are walked recursively by Assimp and by the loader.
constexpr size_t kGltfMaxNodeDepth = 1000;

// The deepest nesting of arrays and objects, counted outside strings, capped at kGltfMaxDepth+1.
int jsonDepth(std::string_view text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > kGltfMaxDepth) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

class GltfChecker {
 public:
  // `bin` is the .glb's BIN chunk (nullptr when there is none).
  GltfChecker(const Json& doc, const char* bin, uint64_t bin_size, const std::string& directory,
              bool from_memory)
      : doc_(doc),
        bin_(bin),
        bin_size_(bin_size),
        has_bin_(bin != nullptr),
        directory_(directory),
        from_memory_(from_memory) {}

  std::string run() {
    if (!doc_.is_object()) return "the document is not a JSON object";
    if (!checkAsset() || !checkExtensions() || !collectCounts() || !checkNames(doc_, 0) ||
        !checkBuffers() || !checkBufferViews() || !checkAccessors() || !checkImages() ||
        !checkTextures() || !checkMaterials() || !checkMeshes() || !checkSkins() ||
        !checkCameras() || !checkNodes() || !checkScenes() || !checkAnimations())
      return problem_;
    return {};
  }

 private:
  bool fail(const std::string& problem) {
    if (problem_.empty()) problem_ = problem;
    return false;
  }

  // The top-level array `key` (absent: empty), or a failure if it is not an array of objects.
  bool list(const char* key, const Json** out) {
    static const Json kEmpty = Json::array();
    *out = &kEmpty;
    const auto it = doc_.find(key);
    if (it == doc_.end()) return true;
    if (!it->is_array()) return fail(std::string("'") + key + "' is not an array");
    for (size_t i = 0; i < it->size(); ++i)
      if (!(*it)[i].is_object())
        return fail(std::string(key) + "[" + std::to_string(i) + "] is not an object");
    *out = &*it;
    return true;
  }

  static bool isCount(const Json& v) { return v.is_number_integer() && v.get<int64_t>() >= 0; }

  // `object[key]` must be a non-negative integer below `count` (absent is fine unless required).
  bool index(const Json& object, const char* key, const std::string& where, size_t count,
             const char* of, bool required, int64_t* out = nullptr) {
    const auto it = object.find(key);
    if (it == object.end()) {
      if (required) return fail(where + " has no '" + key + "'");
      if (out != nullptr) *out = -1;
      return true;
    }
    return indexValue(*it, where + "." + key, count, of, out);
  }

  bool indexValue(const Json& v, const std::string& where, size_t count, const char* of,
                  int64_t* out = nullptr) {
    if (!isCount(v)) return fail(where + " is not an index");
    const int64_t i = v.get<int64_t>();
    if (static_cast<uint64_t>(i) >= count)
      return fail(where + " " + std::to_string(i) + " out of range (" + std::to_string(count) +
                  " " + of + ")");
    if (out != nullptr) *out = i;
    return true;
  }

  bool numberArray(const Json& object, const char* key, const std::string& where, size_t size) {
    const auto it = object.find(key);
    if (it == object.end()) return true;
    if (!it->is_array() || it->size() != size)
      return fail(where + "." + key + " is not an array of " + std::to_string(size) + " numbers");
    for (const Json& n : *it)
      if (!n.is_number()) return fail(where + "." + key + " holds a non-number");
    return true;
  }

  bool checkAsset() {
    const auto asset = doc_.find("asset");
    if (asset == doc_.end() || !asset->is_object()) return fail("no 'asset' object");
    const auto version = asset->find("version");
    if (version == asset->end() || !version->is_string()) return fail("asset has no version");
    const std::string v = version->get<std::string>();
    // Assimp hands glTF 1.0 to a different importer.
    if (v.empty() || v[0] != '2') return fail("glTF version '" + v + "' is not 2.x");
    return true;
  }

  bool checkExtensions() {
    for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
      const auto it = doc_.find(key);
      if (it == doc_.end()) continue;
      if (!it->is_array()) return fail(std::string("'") + key + "' is not an array");
      for (const Json& e : *it) {
        if (!e.is_string()) return fail(std::string("'") + key + "' holds a non-string");
        const std::string name = e.get<std::string>();
        // Draco data is decoded by a library whose input is not checked here; lights index an
        // array Assimp sizes separately from the nodes that name them.
        if (name == "KHR_draco_mesh_compression" || name == "KHR_lights_punctual")
          return fail("extension " + name + " is not supported");
      }
    }
    return true;
  }

  bool collectCounts() {
    return list("buffers", &buffers_) && list("bufferViews", &views_) &&
           list("accessors", &accessors_) && list("images", &images_) &&
           list("samplers", &samplers_) && list("textures", &textures_) &&
           list("materials", &materials_) && list("meshes", &meshes_) && list("skins", &skins_) &&
           list("cameras", &cameras_) && list("nodes", &nodes_) && list("scenes", &scenes_) &&
           list("animations", &animations_);
  }

  // Every "name" anywhere, bounded; the walk is bounded by jsonDepth.
  bool checkNames(const Json& v, int depth) {
    if (v.is_object()) {
      for (auto it = v.begin(); it != v.end(); ++it) {
        if (it.key() == "name" && it->is_string() &&
            it->get_ref<const std::string&>().size() > kGltfMaxName)
          return fail("a name longer than " + std::to_string(kGltfMaxName) + " bytes");
        if (!checkNames(*it, depth + 1)) return false;
      }
    } else if (v.is_array()) {
      for (const Json& e : v)
        if (!checkNames(e, depth + 1)) return false;
    }
    return true;
  }

  bool checkBuffers() {
    for (size_t b = 0; b < buffers_->size(); ++b) {
      const Json& buffer = (*buffers_)[b];
      const std::string where = "buffers[" + std::to_string(b) + "]";
      const auto length = buffer.find("byteLength");
      if (length == buffer.end() || !isCount(*length) || length->get<int64_t>() == 0)
        return fail(where + " has no positive byteLength");
      const uint64_t byte_length = length->get<uint64_t>();
      buffer_lengths_.push_back(byte_length);
      const auto uri = buffer.find("uri");
      if (uri == buffer.end()) {
        // Only a .glb's first buffer may leave the uri out: it is the BIN chunk.
        if (b != 0 || !has_bin_) return fail(where + " has no uri and there is no BIN chunk");
        if (byte_length > bin_size_)
          return fail(where + " byteLength " + std::to_string(byte_length) +
                      " is more than the BIN chunk's " + std::to_string(bin_size_) + " bytes");
        continue;
      }
      if (!uri->is_string()) return fail(where + ".uri is not a string");
      const std::string& text = uri->get_ref<const std::string&>();
      if (text.rfind("data:", 0) == 0) {
        uint64_t decoded = 0;
        if (!base64Length(text, &decoded))
          return fail(where + ".uri is a data URI without valid base64 data");
        if (decoded < byte_length)
          return fail(where + " byteLength " + std::to_string(byte_length) +
                      " but its data holds " + std::to_string(decoded) + " bytes");
        continue;
      }
      if (!fileBacked(text, byte_length, where)) return false;
    }
    return true;
  }

  // The decoded length of a data URI's base64 payload; false if it is not valid base64.
  static bool base64Length(const std::string& uri, uint64_t* decoded) {
    const size_t comma = uri.find(',');
    if (comma == std::string::npos ||
        uri.compare(comma - std::min<size_t>(comma, 7), std::min<size_t>(comma, 7), ";base64") != 0)
      return false;
    size_t n = uri.size() - comma - 1, padding = 0;
    for (size_t i = comma + 1; i < uri.size(); ++i) {
      const char c = uri[i];
      const bool alphabet = std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/';
      if (c == '=' && i + 2 >= uri.size()) {
        ++padding;
      } else if (!alphabet || padding > 0) {
        return false;
      }
    }
    if (n % 4 != 0) return false;
    *decoded = n / 4 * 3 - padding;
    return true;
  }

  // A buffer in a file next to the .gltf: only when loading by path, only a plain relative
  // name inside the file's directory, and the file must hold byteLength bytes.
  bool fileBacked(const std::string& uri, uint64_t byte_length, const std::string& where) {
    if (from_memory_)
      return fail(where + " refers to the file '" + uri +
                  "', which a load from memory cannot resolve");
    if (uri.empty() || uri[0] == '/' || uri.find(':') != std::string::npos ||
        uri.find('\\') != std::string::npos || uri.find("..") != std::string::npos)
      return fail(where + ".uri '" + uri + "' is not a relative file name");
    std::error_code error;
    const std::filesystem::path file = std::filesystem::path(directory_) / uri;
    const uintmax_t file_size = std::filesystem::file_size(file, error);
    if (error) return fail(where + " refers to '" + uri + "', which cannot be read");
    if (file_size < byte_length)
      return fail(where + " byteLength " + std::to_string(byte_length) + " but '" + uri +
                  "' holds " + std::to_string(file_size) + " bytes");
    return true;
  }

  bool checkBufferViews() {
    for (size_t v = 0; v < views_->size(); ++v) {
      const Json& view = (*views_)[v];
      const std::string where = "bufferViews[" + std::to_string(v) + "]";
      int64_t buffer = 0;
      if (!index(view, "buffer", where, buffers_->size(), "buffers", true, &buffer)) return false;
      const auto offset = view.find("byteOffset");
      const auto length = view.find("byteLength");
      const auto stride = view.find("byteStride");
      if (offset != view.end() && !isCount(*offset))
        return fail(where + ".byteOffset is not a count");
      if (length == view.end() || !isCount(*length) || length->get<int64_t>() == 0)
        return fail(where + " has no positive byteLength");
      const uint64_t start = offset == view.end() ? 0 : offset->get<uint64_t>();
      const uint64_t size = length->get<uint64_t>();
      const uint64_t available = buffer_lengths_[static_cast<size_t>(buffer)];
      if (start > available || size > available - start)
        return fail(where + " (bytes " + std::to_string(start) + " + " + std::to_string(size) +
                    ") is outside buffer " + std::to_string(buffer) + " of " +
                    std::to_string(available) + " bytes");
      uint64_t byte_stride = 0;
      if (stride != view.end()) {
        if (!isCount(*stride) || stride->get<int64_t>() < 4 || stride->get<int64_t>() > 252 ||
            stride->get<int64_t>() % 4 != 0)
          return fail(where + ".byteStride is not a multiple of 4 in [4, 252]");
        byte_stride = stride->get<uint64_t>();
      }
      view_buffers_.push_back(static_cast<size_t>(buffer));
      view_offsets_.push_back(start);
      view_sizes_.push_back(size);
      view_strides_.push_back(byte_stride);
    }
    return true;
  }

  struct AccessorInfo {
    std::string type;   // SCALAR, VEC2, ..., MAT4
    int component = 0;  // componentType
    bool normalized = false;
    uint64_t count = 0;
    size_t view = 0;
    uint64_t byte_offset = 0;  // inside the view
    uint64_t stride = 0;       // between elements, as Assimp reads them
  };

  bool checkAccessors() {
    for (size_t a = 0; a < accessors_->size(); ++a) {
      const Json& accessor = (*accessors_)[a];
      const std::string where = "accessors[" + std::to_string(a) + "]";
      if (accessor.contains("sparse")) return fail(where + ": sparse accessors are not supported");
      int64_t view = 0;
      // Without a view the specification means zeros; Assimp 5.2 reads through a null pointer.
      if (!index(accessor, "bufferView", where, views_->size(), "bufferViews", true, &view))
        return false;
      AccessorInfo info;
      const auto component = accessor.find("componentType");
      const auto type = accessor.find("type");
      const auto count = accessor.find("count");
      const auto offset = accessor.find("byteOffset");
      const auto normalized = accessor.find("normalized");
      if (component == accessor.end() || !component->is_number_integer())
        return fail(where + " has no componentType");
      info.component = static_cast<int>(component->get<int64_t>());
      const uint64_t component_size = componentSize(info.component);
      if (component_size == 0)
        return fail(where + ".componentType " + std::to_string(info.component) +
                    " is not a glTF type");
      if (type == accessor.end() || !type->is_string()) return fail(where + " has no type");
      info.type = type->get<std::string>();
      const uint64_t components = componentCount(info.type);
      if (components == 0) return fail(where + ".type '" + info.type + "' is not a glTF type");
      if (count == accessor.end() || !isCount(*count) || count->get<int64_t>() == 0)
        return fail(where + " has no positive count");
      info.count = count->get<uint64_t>();
      if (offset != accessor.end() && !isCount(*offset))
        return fail(where + ".byteOffset is not a count");
      if (normalized != accessor.end()) {
        if (!normalized->is_boolean()) return fail(where + ".normalized is not a boolean");
        info.normalized = normalized->get<bool>();
      }
      const uint64_t element = component_size * components;
      const uint64_t stride = view_strides_[static_cast<size_t>(view)] != 0
                                  ? view_strides_[static_cast<size_t>(view)]
                                  : element;
      if (stride < element)
        return fail(where + ": elements of " + std::to_string(element) +
                    " bytes in a view of stride " + std::to_string(stride));
      const uint64_t start = offset == accessor.end() ? 0 : offset->get<uint64_t>();
      const uint64_t available = view_sizes_[static_cast<size_t>(view)];
      info.view = static_cast<size_t>(view);
      info.byte_offset = start;
      info.stride = stride;
      // count is at most 2^63 and the view a few GB at most, so the product is checked first.
      if (start > available || info.count - 1 > (available - start) / stride ||
          (info.count - 1) * stride + element > available - start)
        return fail(where + " (" + std::to_string(info.count) + " x " + std::to_string(element) +
                    " bytes from byte " + std::to_string(start) + ") is outside bufferView " +
                    std::to_string(view) + " of " + std::to_string(available) + " bytes");
      accessor_info_.push_back(info);
    }
    return true;
  }

  static uint64_t componentSize(int type) {
    switch (type) {
      case 5120:
      case 5121:
        return 1;  // byte, unsigned byte
      case 5122:
      case 5123:
        return 2;  // short, unsigned short
      case 5125:
      case 5126:
        return 4;  // unsigned int, float
      default:
        return 0;
    }
  }
  static uint64_t componentCount(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    if (type == "MAT2") return 4;
    if (type == "MAT3") return 9;
    if (type == "MAT4") return 16;
    return 0;
  }

  // The accessor `object[key]` (required), with its type one of `types` and its component type
  // float or, if `integers` names them, one of those (normalized where the specification says).
  bool typedAccessor(const Json& object, const char* key, const std::string& where,
                     std::initializer_list<const char*> types,
                     std::initializer_list<int> components, const AccessorInfo** out) {
    int64_t a = 0;
    if (!index(object, key, where, accessors_->size(), "accessors", true, &a)) return false;
    const AccessorInfo& info = accessor_info_[static_cast<size_t>(a)];
    bool type_ok = false, component_ok = false;
    for (const char* t : types) type_ok = type_ok || info.type == t;
    for (const int c : components) component_ok = component_ok || info.component == c;
    if (!type_ok || !component_ok)
      return fail(where + "." + key + ": accessor " + std::to_string(a) + " is " + info.type +
                  " of component type " + std::to_string(info.component) +
                  ", which this use does not allow");
    *out = &info;
    return true;
  }

  bool checkImages() {
    for (size_t i = 0; i < images_->size(); ++i) {
      const Json& image = (*images_)[i];
      const std::string where = "images[" + std::to_string(i) + "]";
      if (!index(image, "bufferView", where, views_->size(), "bufferViews", false)) return false;
      const auto uri = image.find("uri");
      if (uri != image.end() && !uri->is_string()) return fail(where + ".uri is not a string");
      if (uri == image.end() && !image.contains("bufferView"))
        return fail(where + " has neither uri nor bufferView");
    }
    return true;
  }

  bool checkTextures() {
    for (size_t t = 0; t < textures_->size(); ++t) {
      const Json& texture = (*textures_)[t];
      const std::string where = "textures[" + std::to_string(t) + "]";
      if (!index(texture, "source", where, images_->size(), "images", false) ||
          !index(texture, "sampler", where, samplers_->size(), "samplers", false))
        return false;
    }
    return true;
  }

  // Texture references sit in objects named "...Texture" anywhere inside a material (core and
  // extensions alike), each with an "index" and an optional "texCoord".
  bool checkTextureRefs(const Json& v, const std::string& where, int depth) {
    if (!v.is_object()) return true;
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string& key = it.key();
      const std::string here = where + "." + key;
      const bool texture = key.size() >= 7 && key.compare(key.size() - 7, 7, "Texture") == 0;
      if (texture) {
        if (!it->is_object()) return fail(here + " is not an object");
        if (!index(*it, "index", here, textures_->size(), "textures", true)) return false;
        const auto coord = it->find("texCoord");
        if (coord != it->end() && (!isCount(*coord) || coord->get<int64_t>() > 7))
          return fail(here + ".texCoord is not a texture coordinate set");
      }
      if (depth < kGltfMaxDepth && !checkTextureRefs(*it, here, depth + 1)) return false;
    }
    return true;
  }

  bool checkMaterials() {
    for (size_t m = 0; m < materials_->size(); ++m)
      if (!checkTextureRefs((*materials_)[m], "materials[" + std::to_string(m) + "]", 0))
        return false;
    return true;
  }

  bool checkMeshes() {
    static const int kFloat = 5126, kUByte = 5121, kUShort = 5123, kUInt = 5125;
    for (size_t m = 0; m < meshes_->size(); ++m) {
      const Json& mesh = (*meshes_)[m];
      const std::string mesh_where = "meshes[" + std::to_string(m) + "]";
      const auto primitives = mesh.find("primitives");
      if (primitives == mesh.end() || !primitives->is_array() || primitives->empty())
        return fail(mesh_where + " has no primitives");
      for (size_t p = 0; p < primitives->size(); ++p) {
        const Json& primitive = (*primitives)[p];
        const std::string where = mesh_where + ".primitives[" + std::to_string(p) + "]";
        if (!primitive.is_object()) return fail(where + " is not an object");
        if (primitive.contains("targets")) return fail(where + ": morph targets are not supported");
        if (!index(primitive, "material", where, materials_->size(), "materials", false))
          return false;
        const auto attributes = primitive.find("attributes");
        if (attributes == primitive.end() || !attributes->is_object())
          return fail(where + " has no attributes");
        const AccessorInfo* position = nullptr;
        if (!typedAccessor(*attributes, "POSITION", where + ".attributes", {"VEC3"}, {kFloat},
                           &position))
          return false;
        for (auto it = attributes->begin(); it != attributes->end(); ++it) {
          const std::string& name = it.key();
          const std::string here = where + ".attributes";
          const AccessorInfo* info = nullptr;
          bool ok = true;
          if (name == "NORMAL") {
            ok = typedAccessor(*attributes, "NORMAL", here, {"VEC3"}, {kFloat}, &info);
          } else if (name == "TANGENT") {
            ok = typedAccessor(*attributes, "TANGENT", here, {"VEC4"}, {kFloat}, &info);
          } else if (name.rfind("TEXCOORD_", 0) == 0) {
            ok = typedAccessor(*attributes, name.c_str(), here, {"VEC2"}, {kFloat, kUByte, kUShort},
                               &info);
          } else if (name.rfind("COLOR_", 0) == 0) {
            ok = typedAccessor(*attributes, name.c_str(), here, {"VEC3", "VEC4"},
                               {kFloat, kUByte, kUShort}, &info);
          } else if (name.rfind("JOINTS_", 0) == 0) {
            ok = typedAccessor(*attributes, name.c_str(), here, {"VEC4"}, {kUByte, kUShort}, &info);
          } else if (name.rfind("WEIGHTS_", 0) == 0) {
            ok = typedAccessor(*attributes, name.c_str(), here, {"VEC4"}, {kFloat, kUByte, kUShort},
                               &info);
          } else {
            int64_t unused = 0;
            ok = indexValue(*it, here + "." + name, accessors_->size(), "accessors", &unused);
            if (ok) info = &accessor_info_[static_cast<size_t>(unused)];
          }
          if (!ok) return false;
          // Every attribute of a primitive describes the same vertices.
          if (info->count != position->count)
            return fail(here + "." + name + " has " + std::to_string(info->count) +
                        " elements, POSITION " + std::to_string(position->count));
        }
        const auto mode_it = primitive.find("mode");
        int64_t mode = 4;
        if (mode_it != primitive.end()) {
          if (!mode_it->is_number_integer() || mode_it->get<int64_t>() < 0 ||
              mode_it->get<int64_t>() > 6)
            return fail(where + ".mode is not a glTF primitive mode");
          mode = mode_it->get<int64_t>();
        }
        uint64_t elements = position->count;
        if (primitive.contains("indices")) {
          const AccessorInfo* indices = nullptr;
          if (!typedAccessor(primitive, "indices", where, {"SCALAR"}, {kUByte, kUShort, kUInt},
                             &indices))
            return false;
          elements = indices->count;
          if (mode == 2 && !lineLoopIndicesInRange(*indices, position->count, where)) return false;
        }
        // Assimp sizes strips and fans as count - 2 faces and loops as count - 1 edges.
        const uint64_t minimum = mode == 5 || mode == 6 ? 3 : (mode == 2 || mode == 3) ? 2 : 1;
        if (elements < minimum)
          return fail(where + ": " + std::to_string(elements) + " vertices for primitive mode " +
                      std::to_string(mode));
      }
    }
    return true;
  }

  // Assimp 5.2 drops each segment of an indexed line loop that names a vertex past the vertex
  // count, then closes the loop to the first vertex of the first segment it kept: with none kept
  // that is a read through a null face. The specification requires every index to name a
  // vertex, so a line loop's indices are all checked, not only the ones that would crash.
  bool lineLoopIndicesInRange(const AccessorInfo& indices, uint64_t vertices,
                              const std::string& where) {
    const uint64_t element = componentSize(indices.component);
    const uint64_t first = view_offsets_[indices.view] + indices.byte_offset;
    const uint64_t length = (indices.count - 1) * indices.stride + element;
    std::string bytes;
    if (!readBuffer(view_buffers_[indices.view], first, length, where + ".indices", &bytes))
      return false;
    for (uint64_t i = 0; i < indices.count; ++i) {
      uint32_t value = 0;  // little-endian, as on x86
      std::memcpy(&value, bytes.data() + i * indices.stride, element);
      if (value >= vertices)
        return fail(where + ": line loop index " + std::to_string(value) + " (element " +
                    std::to_string(i) + ") is past the " + std::to_string(vertices) +
                    " vertices, which Assimp 5.2 cannot close the loop over");
    }
    return true;
  }

  // Bytes [offset, offset + length) of buffer `b`, which checkBuffers and checkAccessors proved
  // to exist: the BIN chunk, a data URI's base64 payload, or a file next to the .gltf.
  bool readBuffer(size_t b, uint64_t offset, uint64_t length, const std::string& where,
                  std::string* out) {
    const Json& buffer = (*buffers_)[b];
    const auto uri = buffer.find("uri");
    if (uri == buffer.end()) {
      out->assign(bin_ + offset, length);
      return true;
    }
    const std::string& text = uri->get_ref<const std::string&>();
    if (text.rfind("data:", 0) == 0) {
      decodeBase64Range(text.substr(text.find(',') + 1), offset, length, out);
      return true;
    }
    std::ifstream file(std::filesystem::path(directory_) / text, std::ios::binary);
    out->resize(length);
    if (!file.seekg(static_cast<std::streamoff>(offset)) ||
        !file.read(out->data(), static_cast<std::streamsize>(length)))
      return fail(where + ": '" + text + "' cannot be read");
    return true;
  }

  // Bytes [offset, offset + length) of the data `payload` encodes; base64Length proved it
  // valid and long enough. Only the groups of 4 characters covering the range are decoded.
  static void decodeBase64Range(std::string_view payload, uint64_t offset, uint64_t length,
                                std::string* out) {
    const auto sextet = [](char c) -> uint32_t {
      if (c >= 'A' && c <= 'Z') return static_cast<uint32_t>(c - 'A');
      if (c >= 'a' && c <= 'z') return static_cast<uint32_t>(c - 'a' + 26);
      if (c >= '0' && c <= '9') return static_cast<uint32_t>(c - '0' + 52);
      return c == '+' ? 62 : c == '/' ? 63 : 0;  // '=' padding decodes as zero bits
    };
    out->clear();
    const uint64_t first_group = offset / 3, end = offset + length;
    for (uint64_t group = first_group; group * 3 < end; ++group) {
      uint32_t bits = 0;
      for (int k = 0; k < 4; ++k) bits = (bits << 6) | sextet(payload[group * 4 + k]);
      for (int k = 0; k < 3; ++k) {
        const uint64_t at = group * 3 + k;
        if (at >= offset && at < end)
          out->push_back(static_cast<char>((bits >> (16 - 8 * k)) & 255));
      }
    }
  }

  bool checkSkins() {
    for (size_t s = 0; s < skins_->size(); ++s) {
      const Json& skin = (*skins_)[s];
      const std::string where = "skins[" + std::to_string(s) + "]";
      const auto joints = skin.find("joints");
      if (joints == skin.end() || !joints->is_array() || joints->empty())
        return fail(where + " has no joints");
      for (size_t j = 0; j < joints->size(); ++j)
        if (!indexValue((*joints)[j], where + ".joints[" + std::to_string(j) + "]", nodes_->size(),
                        "nodes"))
          return false;
      if (!index(skin, "skeleton", where, nodes_->size(), "nodes", false)) return false;
      // Optional in the specification (identity matrices); Assimp 5.2 dereferences it anyway.
      if (!skin.contains("inverseBindMatrices"))
        return fail(where + " has no inverseBindMatrices, which Assimp 5.2 cannot do without");
      const AccessorInfo* matrices = nullptr;
      if (!typedAccessor(skin, "inverseBindMatrices", where, {"MAT4"}, {5126}, &matrices))
        return false;
      if (matrices->count < joints->size())
        return fail(where + ".inverseBindMatrices has " + std::to_string(matrices->count) +
                    " matrices for " + std::to_string(joints->size()) + " joints");
    }
    return true;
  }

  bool checkCameras() {
    for (size_t c = 0; c < cameras_->size(); ++c) {
      const Json& camera = (*cameras_)[c];
      const std::string where = "cameras[" + std::to_string(c) + "]";
      const auto type = camera.find("type");
      if (type == camera.end() || !type->is_string()) return fail(where + " has no type");
      const std::string t = type->get<std::string>();
      if (t != "perspective" && t != "orthographic") return fail(where + ".type '" + t + "'");
      const auto params = camera.find(t);
      if (params == camera.end() || !params->is_object())
        return fail(where + " has no '" + t + "' object");
    }
    return true;
  }

  bool checkNodes() {
    const size_t n = nodes_->size();
    std::vector<int64_t> parent(n, -1);
    for (size_t i = 0; i < n; ++i) {
      const Json& node = (*nodes_)[i];
      const std::string where = "nodes[" + std::to_string(i) + "]";
      int64_t mesh = -1, skin = -1;
      if (!index(node, "mesh", where, meshes_->size(), "meshes", false, &mesh) ||
          !index(node, "skin", where, skins_->size(), "skins", false, &skin) ||
          !index(node, "camera", where, cameras_->size(), "cameras", false) ||
          !numberArray(node, "matrix", where, 16) || !numberArray(node, "translation", where, 3) ||
          !numberArray(node, "rotation", where, 4) || !numberArray(node, "scale", where, 3))
        return false;
      if (skin >= 0 && mesh < 0) return fail(where + " has a skin but no mesh");
      const auto children = node.find("children");
      if (children == node.end()) continue;
      if (!children->is_array()) return fail(where + ".children is not an array");
      for (size_t c = 0; c < children->size(); ++c) {
        int64_t child = 0;
        if (!indexValue((*children)[c], where + ".children[" + std::to_string(c) + "]", n, "nodes",
                        &child))
          return false;
        // A tree: one parent per node (this also rules out a node being its own child twice).
        if (parent[static_cast<size_t>(child)] >= 0)
          return fail("node " + std::to_string(child) + " is a child of nodes " +
                      std::to_string(parent[static_cast<size_t>(child)]) + " and " +
                      std::to_string(i));
        parent[static_cast<size_t>(child)] = static_cast<int64_t>(i);
      }
    }
    // With one parent each, a cycle is a chain of parents that never reaches a root; the walk
    // up from each node also bounds the depth.
    for (size_t i = 0; i < n; ++i) {
      size_t depth = 0;
      for (int64_t p = parent[i]; p >= 0; p = parent[static_cast<size_t>(p)]) {
        if (++depth > std::min(n, kGltfMaxNodeDepth))
          return fail("node " + std::to_string(i) + " is in a cycle of children, or deeper than " +
                      std::to_string(kGltfMaxNodeDepth));
      }
    }
    node_parents_ = std::move(parent);
    return true;
  }

  bool checkScenes() {
    for (size_t s = 0; s < scenes_->size(); ++s) {
      const Json& scene = (*scenes_)[s];
      const std::string where = "scenes[" + std::to_string(s) + "]";
      const auto nodes = scene.find("nodes");
      if (nodes == scene.end()) continue;
      if (!nodes->is_array()) return fail(where + ".nodes is not an array");
      for (size_t i = 0; i < nodes->size(); ++i) {
        int64_t node = 0;
        if (!indexValue((*nodes)[i], where + ".nodes[" + std::to_string(i) + "]", nodes_->size(),
                        "nodes", &node))
          return false;
        if (node_parents_[static_cast<size_t>(node)] >= 0)
          return fail(where + ".nodes[" + std::to_string(i) + "] names node " +
                      std::to_string(node) + ", which has a parent");
      }
    }
    return index(doc_, "scene", "the document", scenes_->size(), "scenes", false);
  }

  bool checkAnimations() {
    for (size_t a = 0; a < animations_->size(); ++a) {
      const Json& animation = (*animations_)[a];
      const std::string where = "animations[" + std::to_string(a) + "]";
      const auto samplers = animation.find("samplers");
      const auto channels = animation.find("channels");
      if (samplers == animation.end() || !samplers->is_array() || channels == animation.end() ||
          !channels->is_array())
        return fail(where + " has no samplers or no channels");
      for (size_t c = 0; c < channels->size(); ++c) {
        const Json& channel = (*channels)[c];
        const std::string here = where + ".channels[" + std::to_string(c) + "]";
        if (!channel.is_object()) return fail(here + " is not an object");
        int64_t sampler_index = 0;
        if (!index(channel, "sampler", here, samplers->size(), "samplers", true, &sampler_index))
          return false;
        const auto target = channel.find("target");
        if (target == channel.end() || !target->is_object()) return fail(here + " has no target");
        if (!index(*target, "node", here + ".target", nodes_->size(), "nodes", true)) return false;
        const auto path = target->find("path");
        if (path == target->end() || !path->is_string()) return fail(here + ".target has no path");
        const std::string p = path->get<std::string>();
        if (p == "weights") return fail(here + ": morph target weights are not supported");
        if (p != "translation" && p != "rotation" && p != "scale")
          return fail(here + ".target.path '" + p + "' is not a glTF path");
        const Json& sampler = (*samplers)[static_cast<size_t>(sampler_index)];
        const std::string at = where + ".samplers[" + std::to_string(sampler_index) + "]";
        if (!sampler.is_object()) return fail(at + " is not an object");
        const AccessorInfo* input = nullptr;
        const AccessorInfo* output = nullptr;
        const bool rotation = p == "rotation";
        if (!typedAccessor(sampler, "input", at, {"SCALAR"}, {5126}, &input) ||
            !typedAccessor(sampler, "output", at, {rotation ? "VEC4" : "VEC3"},
                           rotation ? std::initializer_list<int>{5126, 5120, 5121, 5122, 5123}
                                    : std::initializer_list<int>{5126},
                           &output))
          return false;
        const auto interpolation = sampler.find("interpolation");
        std::string mode = "LINEAR";
        if (interpolation != sampler.end()) {
          if (!interpolation->is_string()) return fail(at + ".interpolation is not a string");
          mode = interpolation->get<std::string>();
        }
        if (mode != "LINEAR" && mode != "STEP" && mode != "CUBICSPLINE")
          return fail(at + ".interpolation '" + mode + "' is not a glTF interpolation");
        // One output per key, three (in-tangent, value, out-tangent) for cubic splines; Assimp
        // reads that many without looking at the output's count.
        const uint64_t needed = input->count * (mode == "CUBICSPLINE" ? 3 : 1);
        if (output->count < needed)
          return fail(at + " has " + std::to_string(input->count) + " keys but " +
                      std::to_string(output->count) + " output values");
      }
    }
    return true;
  }

  const Json& doc_;
  const char* const bin_;
  const uint64_t bin_size_;
  const bool has_bin_;
  const std::string directory_;
  const bool from_memory_;
  std::string problem_;
  const Json* buffers_ = nullptr;
  const Json* views_ = nullptr;
  const Json* accessors_ = nullptr;
  const Json* images_ = nullptr;
  const Json* samplers_ = nullptr;
  const Json* textures_ = nullptr;
  const Json* materials_ = nullptr;
  const Json* meshes_ = nullptr;
  const Json* skins_ = nullptr;
  const Json* cameras_ = nullptr;
  const Json* nodes_ = nullptr;
  const Json* scenes_ = nullptr;
  const Json* animations_ = nullptr;
  std::vector<uint64_t> buffer_lengths_, view_offsets_, view_sizes_, view_strides_;
  std::vector<size_t> view_buffers_;
  std::vector<AccessorInfo> accessor_info_;
  std::vector<int64_t> node_parents_;
};

// Parses JSON refusing what rapidjson (Assimp's parser) reads differently: a key given twice
// in one object (rapidjson takes the first, nlohmann the last).
bool parseGltfJson(std::string_view text, Json* out, std::string* problem) {
  if (jsonDepth(text) > kGltfMaxDepth) {
    *problem = "JSON nested deeper than " + std::to_string(kGltfMaxDepth) + " levels";
    return false;
  }
  std::vector<std::vector<std::string>> keys;
  std::string duplicate;
  const auto callback = [&](int /*depth*/, Json::parse_event_t event, Json& parsed) {
    if (event == Json::parse_event_t::object_start) {
      keys.emplace_back();
    } else if (event == Json::parse_event_t::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == Json::parse_event_t::key && !keys.empty()) {
      const std::string& key = parsed.get_ref<const std::string&>();
      std::vector<std::string>& seen = keys.back();
      if (duplicate.empty() && std::find(seen.begin(), seen.end(), key) != seen.end())
        duplicate = key;
      seen.push_back(key);
    }
    return true;
  };
  try {
    *out = Json::parse(text.begin(), text.end(), callback);
  } catch (const Json::parse_error& e) {
    // nlohmann also refuses what is not UTF-8, as glTF requires; rapidjson would read it.
    *problem = "the JSON does not parse (byte " + std::to_string(e.byte) + ")";
    return false;
  } catch (const Json::exception& e) {
    // A number beyond double's range (out_of_range 406).
    *problem = std::string("the JSON does not parse: ") + e.what();
    return false;
  }
  if (!duplicate.empty()) {
    *problem = "the key '" + duplicate + "' appears twice in one object";
    return false;
  }
  return true;
}

}  // namespace

std::string checkGltf(const char* data, size_t size, bool binary, const std::string& directory,
                      bool from_memory) {
  std::string_view json(data, size);
  const char* bin = nullptr;
  uint64_t bin_size = 0;
  if (binary) {
    if (std::string problem = checkGlb(data, size); !problem.empty()) return problem;
    // checkGlb proved the chunk lengths; the first chunk must be the JSON, a second the BIN.
    uint32_t length = 0, type = 0;
    std::memcpy(&length, data + 12, 4);
    std::memcpy(&type, data + 16, 4);
    if (type != 0x4E4F534Au) return "the first chunk is not JSON";
    json = std::string_view(data + 20, length);
    // Assimp looks for the BIN chunk after the JSON padded to 4 bytes (padding the format
    // requires), and reads its data from there.
    const size_t next = 20 + ((size_t{length} + 3) & ~size_t{3});
    uint32_t total = 0;
    std::memcpy(&total, data + 8, 4);
    if (total >= next + 8) {
      std::memcpy(&length, data + next, 4);
      std::memcpy(&type, data + next + 4, 4);
      if (type == 0x004E4942u && length <= total - (next + 8)) {
        bin = data + next + 8;
        bin_size = length;
      }
    }
  }
  Json doc;
  std::string problem;
  if (!parseGltfJson(json, &doc, &problem)) return problem;
  return GltfChecker(doc, bin, bin_size, directory, from_memory).run();
}

namespace {

// ---- DirectX .x, text flavour ----
//
// Assimp's XFileParser sizes its arrays from the counts in the file before reading the elements
// (a 4 kB file declaring 240 million vertices allocates 2.9 GB), accepts face indices equal to
// the vertex count, and never compares normal-face or skin-weight indices with anything, which
// its converter then uses as array indices. This walk follows the parser's grammar and its
// tokenizer (words end at white space or at ; , { }, comments start with // or #) and checks
// each count against the bytes left (every element takes at least two) and each index against
// what it indexes.
class XTextChecker {
 public:
  XTextChecker(const char* data, size_t size, size_t max_vertices)
      : p_(data), end_(data + size), max_vertices_(max_vertices) {}

  std::string run() {
    // The 16-byte header ("xof 0303txt 0032"), then the rest of its line.
    p_ += 16;
    untilEndOfLine();
    while (true) {
      const std::string name = token();
      if (!problem_.empty()) return problem_;
      if (name.empty()) break;
      bool ok = true;
      if (name == "template") {
        ok = templateObject();
      } else if (name == "Frame") {
        ok = frame(0);
      } else if (name == "Mesh") {
        ok = mesh();
      } else if (name == "AnimTicksPerSecond") {
        ok = head() && readInt() && closingBrace();
      } else if (name == "AnimationSet") {
        ok = animationSet();
      } else if (name == "Material") {
        ok = material();
      } else if (name != "}") {
        ok = unknownObject();
      }
      if (!ok) return problem_;
    }
    return problem_;
  }

 private:
  bool fail(const std::string& what) {
    if (problem_.empty()) problem_ = "line " + std::to_string(line_) + ": " + what;
    return false;
  }
  size_t left() const { return static_cast<size_t>(end_ - p_); }
  static bool space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

  void untilEndOfLine() {
    while (p_ < end_) {
      const char c = *p_++;
      if (c == '\n' || c == '\r') {
        ++line_;
        return;
      }
    }
  }
  void skipSpace() {
    while (true) {
      while (p_ < end_ && space(*p_)) {
        if (*p_ == '\n') ++line_;
        ++p_;
      }
      if (p_ >= end_) return;
      if (*p_ == '#' || (*p_ == '/' && left() > 1 && p_[1] == '/')) {
        untilEndOfLine();
      } else {
        return;
      }
    }
  }
  std::string token() {
    skipSpace();
    std::string s;
    while (p_ < end_ && !space(*p_)) {
      const char c = *p_;
      if (c == ';' || c == ',' || c == '{' || c == '}') {
        if (s.empty()) s.assign(p_++, 1);
        break;
      }
      s.push_back(*p_++);
    }
    return s;
  }
  bool separator() {
    const std::string t = token();
    return (t == "," || t == ";") || fail("separator ';' or ',' expected");
  }
  void testSeparator() {
    skipSpace();
    if (p_ < end_ && (*p_ == ';' || *p_ == ',')) ++p_;
  }
  bool closingBrace() { return token() == "}" || fail("closing brace expected"); }
  bool semicolon() { return token() == ";" || fail("semicolon expected"); }
  // [name] {
  bool head() {
    const std::string t = token();
    if (t == "{") return true;
    return token() == "{" || fail("opening brace expected");
  }
  bool readInt(uint32_t* out = nullptr) {
    skipSpace();
    const bool negative = p_ < end_ && *p_ == '-';
    if (negative) ++p_;
    if (p_ >= end_ || !std::isdigit(static_cast<unsigned char>(*p_)))
      return fail("number expected");
    uint64_t n = 0;
    while (p_ < end_ && std::isdigit(static_cast<unsigned char>(*p_))) {
      n = std::min<uint64_t>(n * 10 + static_cast<uint64_t>(*p_ - '0'), uint64_t{1} << 40);
      ++p_;
    }
    // Assimp reads into 32 bits, a negative count or index wrapping to a huge one.
    if (out != nullptr) *out = negative || n > 0xffffffffu ? 0xffffffffu : static_cast<uint32_t>(n);
    return separator();
  }
  bool readFloat() {
    skipSpace();
    // fast_atoreal_move's grammar, and the "1.#IND00" / "1.#QNAN0" Assimp accepts.
    for (const char* special : {"-1.#IND00", "1.#IND00", "1.#QNAN0"}) {
      const size_t n = std::strlen(special);
      if (left() >= n && std::memcmp(p_, special, n) == 0) {
        p_ += n;
        return separator();
      }
    }
    if (p_ < end_ && (*p_ == '-' || *p_ == '+')) ++p_;
    const char* digits = p_;
    while (p_ < end_ && (std::isdigit(static_cast<unsigned char>(*p_)) || *p_ == '.')) ++p_;
    if (p_ == digits) return fail("number expected");
    if (p_ < end_ && (*p_ == 'e' || *p_ == 'E')) {
      ++p_;
      if (p_ < end_ && (*p_ == '-' || *p_ == '+')) ++p_;
      while (p_ < end_ && std::isdigit(static_cast<unsigned char>(*p_))) ++p_;
    }
    return separator();
  }
  bool readFloats(int n) {
    for (int i = 0; i < n; ++i)
      if (!readFloat()) return false;
    return true;
  }
  bool vector(int n) {
    if (!readFloats(n)) return false;
    testSeparator();
    return true;
  }
  bool string() {
    skipSpace();
    if (p_ >= end_ || *p_ != '"') return fail("quotation mark expected");
    ++p_;
    while (p_ < end_ && *p_ != '"') ++p_;
    if (left() < 2 || p_[1] != ';') return fail("string not closed by a quotation mark and ';'");
    p_ += 2;
    return true;
  }
  // A count of elements taking at least `bytes` each must fit in what is left of the file.
  bool count(uint32_t* n, size_t bytes, const char* what) {
    if (!readInt(n)) return false;
    if (*n > left() / bytes)
      return fail(std::to_string(*n) + " " + what + " in " + std::to_string(left()) +
                  " bytes of file");
    return true;
  }

  bool templateObject() {
    if (!head()) return false;
    token();  // the GUID
    while (true) {
      const std::string t = token();
      if (t == "}") return true;
      if (t.empty()) return fail("file ends in a template");
    }
  }
  bool unknownObject() {
    while (true) {
      const std::string t = token();
      if (t.empty()) return fail("file ends in an unknown object");
      if (t == "{") break;
    }
    for (size_t open = 1; open > 0;) {
      const std::string t = token();
      if (t.empty()) return fail("file ends in an unknown object");
      if (t == "{") ++open;
      if (t == "}") --open;
    }
    return true;
  }
  bool frame(size_t depth) {
    // Assimp builds and walks the frame tree recursively.
    if (depth > 256) return fail("frames nested deeper than 256");
    if (!head()) return false;
    while (true) {
      const std::string t = token();
      if (t.empty()) return fail("file ends in a frame");
      if (t == "}") return true;
      bool ok = true;
      if (t == "Frame") {
        ok = frame(depth + 1);
      } else if (t == "FrameTransformMatrix") {
        ok = head() && readFloats(16) && semicolon() && closingBrace();
      } else if (t == "Mesh") {
        ok = mesh();
      } else {
        ok = unknownObject();
      }
      if (!ok) return false;
    }
  }

  bool mesh() {
    if (!head()) return false;
    uint32_t vertices = 0, faces = 0;
    if (!count(&vertices, 6, "vertices")) return false;
    total_vertices_ += vertices;
    if (total_vertices_ > max_vertices_)
      return fail("more than " + std::to_string(max_vertices_) + " vertices");
    for (uint32_t v = 0; v < vertices; ++v)
      if (!vector(3)) return false;
    if (!count(&faces, 2, "faces")) return false;
    std::vector<uint32_t> corners(faces);
    for (uint32_t f = 0; f < faces; ++f) {
      if (!count(&corners[f], 2, "face vertices")) return false;
      if (corners[f] < 3) return fail("face " + std::to_string(f) + " has fewer than 3 vertices");
      for (uint32_t c = 0; c < corners[f]; ++c) {
        uint32_t index = 0;
        if (!readInt(&index)) return false;
        // Assimp keeps an index equal to the vertex count, one past the end.
        if (index >= vertices)
          return fail("face " + std::to_string(f) + " names vertex " + std::to_string(index) +
                      " of " + std::to_string(vertices));
      }
      testSeparator();
    }
    while (true) {
      const std::string t = token();
      if (t.empty()) return fail("file ends in a mesh");
      if (t == "}") return true;
      bool ok = true;
      if (t == "MeshNormals") {
        ok = meshNormals(corners);
      } else if (t == "MeshTextureCoords") {
        ok = perVertex(vertices, false);
      } else if (t == "MeshVertexColors") {
        ok = perVertex(vertices, true);
      } else if (t == "MeshMaterialList") {
        ok = materialList(faces);
      } else if (t == "XSkinMeshHeader") {
        ok = head() && readInt() && readInt() && readInt() && closingBrace();
      } else if (t == "SkinWeights") {
        ok = skinWeights(vertices);
      } else {
        ok = unknownObject();
      }
      if (!ok) return false;
    }
  }
  bool meshNormals(const std::vector<uint32_t>& corners) {
    uint32_t normals = 0, faces = 0;
    if (!head() || !count(&normals, 6, "normals")) return false;
    for (uint32_t n = 0; n < normals; ++n)
      if (!vector(3)) return false;
    if (!readInt(&faces)) return false;
    if (faces != corners.size())
      return fail(std::to_string(faces) + " normal faces for " + std::to_string(corners.size()) +
                  " faces");
    for (uint32_t f = 0; f < faces; ++f) {
      uint32_t n = 0;
      if (!readInt(&n)) return false;
      // The converter reads one normal index per corner of the position face.
      if (n != corners[f])
        return fail("normal face " + std::to_string(f) + " has " + std::to_string(n) +
                    " indices, the face " + std::to_string(corners[f]));
      for (uint32_t c = 0; c < n; ++c) {
        uint32_t index = 0;
        if (!readInt(&index)) return false;
        if (index >= normals)
          return fail("normal face " + std::to_string(f) + " names normal " +
                      std::to_string(index) + " of " + std::to_string(normals));
      }
      testSeparator();
    }
    return closingBrace();
  }
  bool perVertex(uint32_t vertices, bool colours) {
    uint32_t n = 0;
    if (!head() || !readInt(&n)) return false;
    if (n != vertices)
      return fail(std::to_string(n) + (colours ? " colours" : " texture coordinates") + " for " +
                  std::to_string(vertices) + " vertices");
    for (uint32_t i = 0; i < n; ++i) {
      if (colours) {
        uint32_t index = 0;
        if (!readInt(&index)) return false;
        if (index >= vertices) return fail("colour of vertex " + std::to_string(index));
        if (!vector(4)) return false;
        testSeparator();
      } else if (!vector(2)) {
        return false;
      }
    }
    return closingBrace();
  }
  bool materialList(uint32_t faces) {
    uint32_t indices = 0;
    if (!head() || !readInt() || !readInt(&indices)) return false;
    if (indices != faces && indices != 1)
      return fail(std::to_string(indices) + " material indices for " + std::to_string(faces) +
                  " faces");
    for (uint32_t i = 0; i < indices; ++i)
      if (!readInt()) return false;
    if (p_ < end_ && *p_ == ';') ++p_;
    while (true) {
      const std::string t = token();
      if (t.empty()) return fail("file ends in a material list");
      if (t == "}") return true;
      bool ok = true;
      if (t == "{") {
        token();
        ok = closingBrace();
      } else if (t == "Material") {
        ok = material();
      } else if (t != ";") {
        ok = unknownObject();
      }
      if (!ok) return false;
    }
  }
  bool material() {
    if (!head() || !vector(4) || !readFloat() || !vector(3) || !vector(3)) return false;
    while (true) {
      const std::string t = token();
      if (t.empty()) return fail("file ends in a material");
      if (t == "}") return true;
      bool ok = true;
      if (t == "TextureFilename" || t == "TextureFileName" || t == "NormalmapFilename" ||
          t == "NormalmapFileName") {
        ok = head() && string() && closingBrace();
      } else {
        ok = unknownObject();
      }
      if (!ok) return false;
    }
  }
  bool skinWeights(uint32_t vertices) {
    uint32_t weights = 0;
    if (!head() || !string() || !count(&weights, 4, "skin weights")) return false;
    for (uint32_t w = 0; w < weights; ++w) {
      uint32_t vertex = 0;
      if (!readInt(&vertex)) return false;
      // The converter stores each weight at its vertex in an array of the mesh's vertices.
      if (vertex >= vertices)
        return fail("skin weight " + std::to_string(w) + " names vertex " + std::to_string(vertex) +
                    " of " + std::to_string(vertices));
    }
    return readFloats(static_cast<int>(std::min<uint32_t>(weights, 1u << 30))) && readFloats(16) &&
           semicolon() && closingBrace();
  }
  bool animationSet() {
    if (!head()) return false;
    while (true) {
      const std::string t = token();
      if (t.empty()) return fail("file ends in an animation set");
      if (t == "}") return true;
      if (!(t == "Animation" ? animation() : unknownObject())) return false;
    }
  }
  bool animation() {
    if (!head()) return false;
    while (true) {
      const std::string t = token();
      if (t.empty()) return fail("file ends in an animation");
      if (t == "}") return true;
      bool ok = true;
      if (t == "AnimationKey") {
        ok = animationKey();
      } else if (t == "{") {
        token();
        ok = closingBrace();
      } else {
        ok = unknownObject();
      }
      if (!ok) return false;
    }
  }
  bool animationKey() {
    uint32_t type = 0, keys = 0;
    if (!head() || !readInt(&type) || !count(&keys, 4, "animation keys")) return false;
    static const uint32_t kValues[] = {4, 3, 3, 16, 16};
    if (type > 4) return fail("unknown animation key type " + std::to_string(type));
    for (uint32_t k = 0; k < keys; ++k) {
      uint32_t values = 0;
      if (!readInt() || !readInt(&values)) return false;
      if (values != kValues[type])
        return fail("animation key " + std::to_string(k) + " has " + std::to_string(values) +
                    " values, its type " + std::to_string(kValues[type]));
      if (!readFloats(static_cast<int>(values))) return false;
      if (type == 1 || type == 2) {
        testSeparator();
      } else if (!semicolon()) {
        return false;
      }
      if (!separator()) return false;
    }
    return closingBrace();
  }

  const char* p_;
  const char* const end_;
  const size_t max_vertices_;
  size_t line_ = 1;
  uint64_t total_vertices_ = 0;
  std::string problem_;
};

}  // namespace

std::string checkX(const char* data, size_t size, size_t max_vertices) {
  if (size < 16 || std::memcmp(data, "xof ", 4) != 0) return "missing 'xof ' header";
  const std::string_view format(data + 8, 4);
  if (format != "txt ")
    return "the '" + std::string(format) + "' flavour of .x is not supported, only text ('txt ')";
  const std::string_view float_size(data + 12, 4);
  if (float_size != "0032" && float_size != "0064")
    return "unknown float size '" + std::string(float_size) + "'";
  if (std::string problem = textProblem(std::string_view(data, size)); !problem.empty())
    return problem;
  return XTextChecker(data, size, max_vertices).run();
}

namespace {

// ---- FBX (ASCII and binary) ----
//
// Assimp 5.2's FBX converter keeps one aiBone per bone name for each mesh and appends it once
// per cluster: two clusters of one skin bound to models of the same name put the same aiBone
// twice into the mesh, and the scene frees it twice (Assimp issue 5085; fuzz-found). The
// objects, their names and the connections are read here from either flavour, the binary
// container's records checked to nest inside the file.

struct FbxObject {
  std::string kind;      // "Model", "Deformer", ...
  std::string name;      // without the "Class::" prefix (ASCII) or "\0\1Class" suffix (binary)
  std::string subclass;  // "LimbNode", "Skin", "Cluster", ...
};

struct FbxDocument {
  std::map<int64_t, FbxObject> objects;
  std::vector<std::pair<int64_t, int64_t>> links;  // object-object connections: child, parent
};

// ASCII FBX: "Key: value, value {" records, ';' comments, quoted strings.
class FbxAsciiReader {
 public:
  FbxAsciiReader(const char* data, size_t size) : p_(data), end_(data + size) {}

  std::string read(FbxDocument* doc) {
    // Only the two scopes that matter are interpreted; the rest is walked for its braces.
    std::vector<std::string> scopes;
    std::string key;
    std::vector<std::string> values;
    while (true) {
      std::string t;
      char kind = 0;
      if (!next(&t, &kind)) return problem_;
      if (kind == 0) break;
      if (kind == 'k' || kind == '{' || kind == '}') {
        // A record ends where the next begins.
        if (!key.empty()) record(scopes, key, values, doc);
        key.clear();
        values.clear();
      }
      if (kind == 'k') {
        key = t;
      } else if (kind == '{') {
        scopes.push_back(t);
        if (scopes.size() > 256) return "FBX scopes nested deeper than 256";
      } else if (kind == '}') {
        if (scopes.empty()) return "unbalanced '}' in the FBX file";
        scopes.pop_back();
      } else if (kind == 'v') {
        values.push_back(t);
      }
    }
    if (!key.empty()) record(scopes, key, values, doc);
    return {};
  }

 private:
  // One token: 'k' a key ("Name:"), '{' (t = the key it opens), '}', 'v' a value, 0 at the end.
  bool next(std::string* t, char* kind) {
    while (p_ < end_) {
      const char c = *p_;
      if (c == ';') {
        while (p_ < end_ && *p_ != '\n') ++p_;
      } else if (std::isspace(static_cast<unsigned char>(c)) || c == ',') {
        ++p_;
      } else {
        break;
      }
    }
    if (p_ >= end_) {
      *kind = 0;
      return true;
    }
    if (*p_ == '{') {
      ++p_;
      *kind = '{';
      *t = last_key_;
      return true;
    }
    if (*p_ == '}') {
      ++p_;
      *kind = '}';
      return true;
    }
    if (*p_ == '"') {
      const char* start = ++p_;
      while (p_ < end_ && *p_ != '"') ++p_;
      if (p_ >= end_) {
        problem_ = "FBX string not closed";
        return false;
      }
      t->assign(start, p_++);
      *kind = 'v';
      return true;
    }
    const char* start = p_;
    while (p_ < end_ && !std::isspace(static_cast<unsigned char>(*p_)) && *p_ != ',' &&
           *p_ != '{' && *p_ != '}' && *p_ != '"' && *p_ != ':')
      ++p_;
    if (p_ < end_ && *p_ == ':') {
      t->assign(start, p_++);
      *kind = 'k';
      last_key_ = *t;
      return true;
    }
    if (p_ == start) ++p_;  // a lone ':' or similar: skip it
    t->assign(start, p_);
    *kind = 'v';
    return true;
  }

  static void record(const std::vector<std::string>& scopes, const std::string& key,
                     const std::vector<std::string>& values, FbxDocument* doc) {
    if (scopes.size() != 1) return;
    long long id = 0;
    if (scopes[0] == "Objects" && values.size() >= 3 && parseInteger(values[0], &id)) {
      std::string name = values[1];
      const size_t colons = name.find("::");
      if (colons != std::string::npos) name.erase(0, colons + 2);
      doc->objects[id] = {key, name, values[2]};
    } else if (scopes[0] == "Connections" && key == "C" && values.size() >= 3 &&
               values[0] == "OO") {
      long long child = 0, parent = 0;
      if (parseInteger(values[1], &child) && parseInteger(values[2], &parent))
        doc->links.emplace_back(child, parent);
    }
  }

  const char* p_;
  const char* const end_;
  std::string last_key_;
  std::string problem_;
};

// Binary FBX: a 27-byte header, then records of (end offset, property count, property bytes,
// name) with nested records up to the end offset; 64-bit fields from version 7500.
class FbxBinaryReader {
 public:
  FbxBinaryReader(const unsigned char* data, size_t size) : data_(data), size_(size) {}

  std::string read(FbxDocument* doc) {
    uint32_t version = 0;
    std::memcpy(&version, data_ + 23, 4);
    wide_ = version >= 7500;
    return records(27, size_, 0, "", doc);
  }

 private:
  uint64_t field(size_t at) const {
    uint64_t v = 0;
    if (wide_) {
      std::memcpy(&v, data_ + at, 8);
    } else {
      uint32_t v32 = 0;
      std::memcpy(&v32, data_ + at, 4);
      v = v32;
    }
    return v;
  }

  std::string records(size_t pos, size_t end, int depth, const std::string& parent,
                      FbxDocument* doc) {
    if (depth > 256) return "FBX records nested deeper than 256";
    const size_t header = wide_ ? 25 : 13;
    while (end - pos >= header) {
      const uint64_t record_end = field(pos);
      const uint64_t properties = field(pos + (wide_ ? 8 : 4));
      const uint64_t property_bytes = field(pos + (wide_ ? 16 : 8));
      const size_t name_length = data_[pos + header - 1];
      if (record_end == 0) return {};  // the null record closing a list
      const size_t name_at = pos + header;
      if (record_end > end || record_end < name_at + name_length ||
          property_bytes > record_end - name_at - name_length)
        return "FBX record at byte " + std::to_string(pos) + " does not fit in its parent";
      const std::string name(reinterpret_cast<const char*>(data_ + name_at), name_length);
      const size_t props_at = name_at + name_length;
      std::vector<std::string> strings;
      std::vector<int64_t> longs;
      size_t p = props_at;
      const size_t props_end = props_at + static_cast<size_t>(property_bytes);
      for (uint64_t i = 0; i < properties; ++i) {
        if (p >= props_end) return "FBX record '" + name + "' has fewer properties than it says";
        const char type = static_cast<char>(data_[p++]);
        size_t length = 0;
        switch (type) {
          case 'C':
          case 'B':
            length = 1;
            break;
          case 'Y':
            length = 2;
            break;
          case 'I':
          case 'F':
            length = 4;
            break;
          case 'D':
            length = 8;
            break;
          case 'L':
            length = 8;
            break;
          case 'S':
          case 'R': {
            if (props_end - p < 4) return "FBX property past its record";
            uint32_t n = 0;
            std::memcpy(&n, data_ + p, 4);
            p += 4;
            length = n;
            break;
          }
          case 'f':
          case 'd':
          case 'l':
          case 'i':
          case 'b': {
            if (props_end - p < 12) return "FBX property past its record";
            uint32_t stored = 0;
            std::memcpy(&stored, data_ + p + 8, 4);
            p += 12;
            length = stored;
            break;
          }
          default:
            return "FBX record '" + name + "' has a property of unknown type";
        }
        if (length > props_end - p) return "FBX property past its record";
        if (type == 'S') strings.emplace_back(reinterpret_cast<const char*>(data_ + p), length);
        if (type == 'L') {
          int64_t v = 0;
          std::memcpy(&v, data_ + p, 8);
          longs.push_back(v);
        }
        p += length;
      }
      if (parent == "Objects" && !longs.empty() && strings.size() >= 2) {
        std::string object_name = strings[0];
        const size_t separator = object_name.find(std::string("\0\1", 2));
        if (separator != std::string::npos) object_name.erase(separator);
        doc->objects[longs[0]] = {name, object_name, strings[1]};
      } else if (parent == "Connections" && name == "C" && longs.size() >= 2 && !strings.empty() &&
                 strings[0] == "OO") {
        doc->links.emplace_back(longs[0], longs[1]);
      }
      if (std::string problem =
              records(props_end, static_cast<size_t>(record_end), depth + 1, name, doc);
          !problem.empty())
        return problem;
      pos = static_cast<size_t>(record_end);
    }
    return {};
  }

  const unsigned char* data_;
  const size_t size_;
  bool wide_ = false;
};

}  // namespace

std::string checkFbx(const char* data, size_t size) {
  FbxDocument doc;
  static const char kBinaryMagic[] = "Kaydara FBX Binary  ";
  const bool binary = size >= 27 && std::memcmp(data, kBinaryMagic, 20) == 0;
  const std::string problem =
      binary ? FbxBinaryReader(reinterpret_cast<const unsigned char*>(data), size).read(&doc)
             : FbxAsciiReader(data, size).read(&doc);
  if (!problem.empty()) return problem;
  // Per skin, the names of the models its clusters bind.
  std::map<int64_t, std::vector<int64_t>> clusters_of_skin;
  std::map<int64_t, std::vector<int64_t>> models_of_cluster;
  const auto is = [&doc](int64_t id, const char* kind, const char* subclass) {
    const auto it = doc.objects.find(id);
    return it != doc.objects.end() && it->second.kind == kind && it->second.subclass == subclass;
  };
  for (const auto& [child, parent] : doc.links) {
    if (is(child, "Deformer", "Cluster") && is(parent, "Deformer", "Skin"))
      clusters_of_skin[parent].push_back(child);
    if (is(parent, "Deformer", "Cluster") && doc.objects.count(child) != 0 &&
        doc.objects.at(child).kind == "Model")
      models_of_cluster[parent].push_back(child);
  }
  for (const auto& [skin, clusters] : clusters_of_skin) {
    std::vector<std::string> names;
    for (const int64_t cluster : clusters) {
      const auto models = models_of_cluster.find(cluster);
      if (models == models_of_cluster.end()) continue;
      for (const int64_t model : models->second) {
        const std::string& name = doc.objects.at(model).name;
        if (std::find(names.begin(), names.end(), name) != names.end())
          return "skin " + std::to_string(skin) + " binds two clusters to bones named '" + name +
                 "', which Assimp 5.2 frees twice";
        names.push_back(name);
      }
    }
  }
  return {};
}

}  // namespace vertexpipe::io::detail
