// SPDX-License-Identifier: MIT
// Structural checks of the OpenMesh formats. OpenMesh's readers take the counts in a header and
// the indices in a face on trust: a face naming vertex 1000 of an 8-vertex file, or a header
// promising more data than the file holds, reads out of bounds or yields silent garbage. These
// checks walk the bytes once, bounded by the buffer, and name the first problem.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <locale>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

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

std::vector<std::string_view> splitWords(std::string_view s) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::strchr(" \t\r\n", s[i]) != nullptr) ++i;
    const size_t start = i;
    while (i < s.size() && std::strchr(" \t\r\n", s[i]) == nullptr) ++i;
    if (i > start) words.push_back(s.substr(start, i - start));
  }
  return words;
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

std::string checkObj(const char* data, size_t size, size_t max_vertices) {
  LineReader lines(data, size);
  std::string_view line;
  size_t positions = 0, texcoords = 0, normals = 0, faces = 0;
  while (lines.next(&line)) {
    const std::vector<std::string_view> words = splitWords(line);
    if (words.empty() || words[0][0] == '#') continue;
    if (words[0] == "v") {
      if (words.size() < 4) return lineMessage(lines.number(), "vertex with fewer than 3 coordinates");
      for (size_t i = 1; i < 4; ++i)
        if (!parseNumber(words[i]))
          return lineMessage(lines.number(), "vertex coordinate '" + std::string(words[i]) +
                                                 "' is not a number");
      if (++positions > max_vertices)
        return "more than " + std::to_string(max_vertices) + " vertices";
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
        for (int part = 0; part < 3; ++part) {
          const size_t slash = corner.find('/');
          const std::string_view field = corner.substr(0, slash);
          if (!field.empty() || part == 0) {
            long long index = 0;
            if (!parseInteger(field, &index))
              return lineMessage(lines.number(), "face index '" + std::string(words[i]) +
                                                     "' is not an integer");
            if (!objIndexValid(index, defined[part]))
              return lineMessage(lines.number(),
                                 std::string("face ") + kinds[part] + " index " +
                                     std::to_string(index) + " out of range (" +
                                     std::to_string(defined[part]) + " defined)");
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
  return {};
}

std::string checkOff(const char* data, size_t size, size_t max_vertices) {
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
  const std::string_view keyword = words[0];
  if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF")
    return "missing OFF keyword";
  if (words.size() > 1 && words[1] == "BINARY") return "binary OFF is not supported";
  // The header's prefixes say what each vertex line holds: ST texcoords, C colour, N normal,
  // 4 homogeneous coordinates. A colour may have 3 or 4 components, so only a minimum is known.
  const std::string_view prefix = keyword.substr(0, keyword.size() - 3);
  if (prefix.find('n') != std::string_view::npos) return "nOFF (n-dimensional) is not supported";
  size_t per_vertex = prefix.find('4') != std::string_view::npos ? 4 : 3;
  if (prefix.find('N') != std::string_view::npos) per_vertex += 3;
  if (prefix.find("ST") != std::string_view::npos) per_vertex += 2;
  words.erase(words.begin());
  if (words.empty() && !nextWords(&words)) return "missing vertex and face counts";
  long long vertex_count = 0, face_count = 0;
  if (words.size() < 2 || !parseInteger(words[0], &vertex_count) ||
      !parseInteger(words[1], &face_count) || vertex_count < 0 || face_count < 0)
    return lineMessage(lines.number(), "expected the vertex and face counts");
  if (static_cast<unsigned long long>(vertex_count) > max_vertices)
    return "header promises " + std::to_string(vertex_count) + " vertices, more than the limit " +
           std::to_string(max_vertices);
  if (vertex_count == 0 || face_count == 0) return "no vertices or no faces";
  for (long long v = 0; v < vertex_count; ++v) {
    if (!nextWords(&words))
      return "file ends after " + std::to_string(v) + " of " + std::to_string(vertex_count) +
             " vertices";
    if (words.size() < per_vertex)
      return lineMessage(lines.number(), "vertex has " + std::to_string(words.size()) +
                                             " values, expected " + std::to_string(per_vertex));
    for (const std::string_view w : words)
      if (!parseNumber(w))
        return lineMessage(lines.number(), "'" + std::string(w) + "' is not a number");
  }
  for (long long f = 0; f < face_count; ++f) {
    if (!nextWords(&words))
      return "file ends after " + std::to_string(f) + " of " + std::to_string(face_count) +
             " faces";
    long long corners = 0;
    if (!parseInteger(words[0], &corners) || corners < 3 ||
        static_cast<size_t>(corners) + 1 > words.size())
      return lineMessage(lines.number(), "bad face vertex count");
    for (long long c = 1; c <= corners; ++c) {
      long long index = 0;
      if (!parseInteger(words[static_cast<size_t>(c)], &index) || index < 0 ||
          index >= vertex_count)
        return lineMessage(lines.number(), "face index '" +
                                               std::string(words[static_cast<size_t>(c)]) +
                                               "' out of range (" +
                                               std::to_string(vertex_count) + " vertices)");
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
      {"char", 1, false, true},     {"int8", 1, false, true},     {"uchar", 1, false, false},
      {"uint8", 1, false, false},   {"short", 2, false, true},    {"int16", 2, false, true},
      {"ushort", 2, false, false},  {"uint16", 2, false, false},  {"int", 4, false, true},
      {"int32", 4, false, true},    {"uint", 4, false, false},    {"uint32", 4, false, false},
      {"float", 4, true, true},     {"float32", 4, true, true},   {"double", 8, true, true},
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

std::string checkPly(const char* data, size_t size, size_t max_vertices) {
  LineReader lines(data, size);
  std::string_view line;
  if (!lines.next(&line) || trim(line) != "ply") return "missing 'ply' magic";
  enum { kAscii, kLittle, kBig } format = kAscii;
  bool have_format = false, ended = false;
  std::vector<PlyElement> elements;
  while (lines.next(&line)) {
    const std::vector<std::string_view> words = splitWords(line);
    if (words.empty()) continue;
    if (words[0] == "end_header") {
      ended = true;
      break;
    }
    if (words[0] == "comment" || words[0] == "obj_info") continue;
    if (words[0] == "format") {
      // OpenMesh's PLYReader::can_u_read loops forever on a version it cannot read as a number;
      // 1.0 is the only version the format has.
      if (words.size() != 3) return lineMessage(lines.number(), "bad format line");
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
    } else if (words[0] == "element") {
      long long count = 0;
      if (words.size() != 3 || !parseInteger(words[2], &count) || count < 0)
        return lineMessage(lines.number(), "bad element line");
      elements.push_back({std::string(words[1]), static_cast<uint64_t>(count), {}});
    } else if (words[0] == "property") {
      if (elements.empty()) return lineMessage(lines.number(), "property before any element");
      PlyProperty p;
      bool ok = false;
      if (words.size() == 5 && words[1] == "list") {
        bool count_float = false, count_signed = false;
        ok = plyType(words[2], &p.count_size, &count_float, &count_signed) && !count_float &&
             plyType(words[3], &p.size, &p.is_float, &p.is_signed);
        p.name = std::string(words[4]);
      } else if (words.size() == 3) {
        ok = plyType(words[1], &p.size, &p.is_float, &p.is_signed);
        p.name = std::string(words[2]);
      }
      if (!ok) return lineMessage(lines.number(), "bad property line");
      elements.back().properties.push_back(p);
    } else {
      return lineMessage(lines.number(), "unknown header keyword '" + std::string(words[0]) + "'");
    }
  }
  if (!ended) return "header has no end_header";
  if (!have_format) return "header has no format line";
  uint64_t vertex_count = 0;
  bool have_vertices = false;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex") {
      vertex_count = e.count;
      have_vertices = true;
    }
  }
  if (!have_vertices || vertex_count == 0) return "no vertices";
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
        splitWords(std::string_view(data + lines.offset(), size - std::min(size, lines.offset())));
    size_t w = 0;
    for (const PlyElement& e : elements) {
      for (uint64_t i = 0; i < e.count; ++i) {
        for (const PlyProperty& p : e.properties) {
          long long items = 1;
          if (p.count_size != 0) {
            if (w >= words.size()) return end_message(e, i);
            if (!parseInteger(words[w++], &items) || items < 0)
              return e.name + " " + std::to_string(i) + ": bad list count";
          }
          for (long long k = 0; k < items; ++k) {
            if (w >= words.size()) return end_message(e, i);
            const std::string_view value = words[w++];
            if (!parseNumber(value))
              return e.name + " " + std::to_string(i) + ": '" + std::string(value) +
                     "' is not a number";
            long long index = 0;
            if (isVertexIndexList(e, p) &&
                (!parseInteger(value, &index) || index < 0 ||
                 static_cast<uint64_t>(index) >= vertex_count))
              return index_message(e, i, index);
          }
        }
      }
    }
    return {};
  }
  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  size_t pos = std::min(size, lines.offset());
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
        if (isVertexIndexList(e, p) && !p.is_float) {
          for (uint64_t k = 0; k < items; ++k) {
            const int64_t index =
                readBinaryInteger(bytes + pos + k * static_cast<size_t>(p.size), p.size,
                                  p.is_signed, big);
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

constexpr unsigned kOmEntityVertex = 0, kOmEntityMesh = 1, kOmEntityFace = 2, kOmEntityEdge = 4,
                   kOmEntityHalfedge = 6, kOmEntitySentinel = 7;
constexpr unsigned kOmTypeCustom = 6, kOmTypeTopology = 7;

}  // namespace

std::string checkOm(const char* data, size_t size, size_t max_vertices) {
  // OpenMesh's own binary format: 'O' 'M', the mesh kind, a version byte, then the vertex, face
  // and edge counts as uint32, then chunks up to a sentinel. OpenMesh indexes its arrays with
  // the handles of the topology chunks unchecked, so every handle is checked against its count.
  if (size < 16 || data[0] != 'O' || data[1] != 'M') return "missing 'OM' magic";
  const unsigned version = static_cast<unsigned char>(data[3]);
  // Version 2.x stores the halfedge topology walked below; 1.x stored faces as vertex lists.
  if ((version >> 5) != 2)
    return "unsupported OM version " + std::to_string(version >> 5) + "." +
           std::to_string(version & 31);
  uint32_t counts[3];
  std::memcpy(counts, data + 4, sizeof(counts));
  const uint64_t vertices = counts[0], faces = counts[1], edges = counts[2];
  if (vertices == 0 || faces == 0) return "no vertices or no faces";
  if (vertices > max_vertices) return "too many vertices";
  // OpenMesh reserves the edges up front: every edge borders a face, so a count beyond 3 per
  // face is corrupt (and a 4-billion count would be allocated before any chunk is read).
  if (edges > 3 * faces)
    return std::to_string(edges) + " edges for " + std::to_string(faces) + " faces";
  // Each vertex needs at least its 12-byte position; each face 3 indices of at least 1 byte.
  if ((uint64_t{12} * vertices + uint64_t{3} * faces) > size)
    return "file too short for " + std::to_string(vertices) + " vertices and " +
           std::to_string(faces) + " faces";

  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  size_t pos = 16;
  while (true) {
    if (size - pos < 2) return "chunk list ends without its sentinel";
    const OmChunk chunk =
        decodeOmChunk(static_cast<uint16_t>(bytes[pos] | (unsigned{bytes[pos + 1]} << 8)));
    const std::string where = "chunk at byte " + std::to_string(pos);
    pos += 2;
    if (chunk.entity == kOmEntitySentinel) return {};
    // Named and custom chunks carry sizes of their own and nothing vertexpipe reads.
    if (chunk.named || chunk.type == kOmTypeCustom)
      return where + ": named or custom properties are not supported";
    uint64_t elements = 0;
    switch (chunk.entity) {
      case kOmEntityVertex: elements = vertices; break;
      case kOmEntityFace: elements = faces; break;
      case kOmEntityEdge: elements = edges; break;
      case kOmEntityHalfedge: elements = 2 * edges; break;
      case kOmEntityMesh: elements = 1; break;
      default: return where + ": unknown entity " + std::to_string(chunk.entity);
    }
    // Topology chunks store integer handles whatever the float bit says.
    const bool topology = chunk.type == kOmTypeTopology;
    const uint64_t scalar = (chunk.is_float && !topology) ? (uint64_t{4} << chunk.bits)
                                                          : (uint64_t{1} << chunk.bits);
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
      if (chunk.entity == kOmEntityHalfedge && chunk.dim == 3) {
        limits[0] = {2 * edges, false, "next halfedge"};
        limits[1] = {vertices, false, "target vertex"};
        limits[2] = {faces, true, "face"};
        limit_count = 3;
      } else if (chunk.entity == kOmEntityVertex && chunk.dim == 1) {
        limits[0] = {2 * edges, true, "vertex halfedge"};
      } else if (chunk.entity == kOmEntityFace && chunk.dim == 1) {
        limits[0] = {2 * edges, false, "face halfedge"};
      } else {
        return where + ": unexpected topology chunk";
      }
      const int width = static_cast<int>(scalar);
      // OpenMesh's circulators walk `next` (and next of opposite) until they come back to where
      // they started; that ends only if `next` is a permutation of the halfedges, so a handle in
      // range but pointed at twice would hang the loader. Count how often each is pointed at.
      std::vector<uint8_t> pointed_at(chunk.entity == kOmEntityHalfedge ? elements : 0, 0);
      for (uint64_t e = 0; e < elements; ++e) {
        for (size_t k = 0; k < limit_count; ++k) {
          const int64_t handle = readBinaryInteger(
              bytes + pos + (e * limit_count + k) * scalar, width, chunk.is_signed, false);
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

}  // namespace vertexpipe::io::detail
