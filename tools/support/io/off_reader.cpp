// SPDX-License-Identifier: MIT
// OFF, read by vertexpipe (loaders.h says why OpenMesh's OFF reader is not used): Geomview's
// [ST][C][N][4]OFF keyword, colours per vertex and face, comments, counts on the keyword line.
// Runs in the child process with the OpenMesh importer it feeds.
#include <algorithm>
#include <cmath>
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

}  // namespace vertexpipe::io::detail
