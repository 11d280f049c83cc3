// SPDX-License-Identifier: MIT
// The Collada (.dae) check, run before Assimp sees the file. Assimp 5.2's Collada importer
// follows the document's cross-references on trust: an accessor's count, stride and offset
// against its array, a <p> list's indices against its inputs, a skin's joint and weight indices
// against its sources and its vertex count against the mesh's. A wrong one reads out of bounds,
// trips an ai_assert (which aborts: Debian builds Assimp without NDEBUG), reserves gigabytes, or
// (a word that is not a number inside <p>) loops forever. This file reads the XML the way
// Assimp's reader (pugixml, parse_full) builds it, then walks the elements Assimp reads and
// accepts a reference only if Assimp will find what it names inside its bounds.
//
// Where Assimp reads something loosely (attributes through pugixml's as_int, which accepts signs,
// hex and trailing junk; number lists through strtoul10, which stops without advancing on a
// stray character) the check accepts only the plain form, so that both read the same values.
// Constructs Assimp 5.2 crashes on whatever their content are refused outright: morph
// controllers, embedded <hex> images, empty image paths. Node instancing is accepted when it
// makes no cycle and builds a bounded tree.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "loaders.h"

namespace vertexpipe::io::detail {
namespace {

constexpr size_t kNone = static_cast<size_t>(-1);
// Assimp walks the node tree and every element's subtree recursively.
constexpr size_t kMaxDepth = 256;
// Counts, strides, offsets and indices: pugixml's as_int reads attributes into an int, and
// Assimp's strtol10 reads <p> indices into one.
constexpr uint64_t kMaxNumber = 0x7fffffff;

// One element of the document, as pugixml builds it.
struct Element {
  std::string_view name;
  std::vector<std::pair<std::string_view, std::string>> attributes;  // references decoded
  // What Assimp reads as the element's value (pugixml's text()): the first CDATA section or
  // PCDATA run among its children that is not blank (blank runs make no node).
  std::string text;
  bool has_text = false;
  bool text_has_reference = false;  // the text held an '&'
  size_t offset = 0;                // of the '<' in the file
  size_t parent = kNone;
  size_t end = 0;  // one past the last descendant: the subtree is (index, end)

  const std::string* attribute(std::string_view key) const {
    for (const auto& [attribute_name, value] : attributes)
      if (attribute_name == key) return &value;
    return nullptr;
  }
};

bool isXmlSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
bool isAsciiLetter(unsigned char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool isDigit(unsigned char c) { return c >= '0' && c <= '9'; }
// pugixml's name characters: letters, '_', ':' and every byte of a multi-byte UTF-8 sequence
// start a name; digits, '-' and '.' may follow.
bool isNameStart(unsigned char c) { return isAsciiLetter(c) || c == '_' || c == ':' || c >= 0x80; }
bool isNameChar(unsigned char c) { return isNameStart(c) || isDigit(c) || c == '-' || c == '.'; }

bool isBlank(std::string_view s) { return std::all_of(s.begin(), s.end(), isXmlSpace); }

// Digits only (no sign: strtoul10 does not read one, and a negative <p> index is clamped to 0).
bool parseUnsigned(std::string_view word, uint64_t* out) {
  if (word.empty() || word.size() > 10) return false;
  uint64_t value = 0;
  for (const char c : word) {
    if (!isDigit(static_cast<unsigned char>(c))) return false;
    value = value * 10 + static_cast<uint64_t>(c - '0');
  }
  if (value > kMaxNumber) return false;
  *out = value;
  return true;
}

// A plain decimal number, finite: the form Assimp's fast_atoreal_move reads as one value, so
// both split a list into the same values.
bool parseFinite(std::string_view word, double* out) {
  if (word.empty() || word.size() > 64) return false;
  size_t i = (word[0] == '+' || word[0] == '-') ? 1 : 0;
  size_t digits = 0;
  while (i < word.size() && isDigit(static_cast<unsigned char>(word[i]))) ++i, ++digits;
  if (i < word.size() && word[i] == '.') {
    ++i;
    while (i < word.size() && isDigit(static_cast<unsigned char>(word[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < word.size() && (word[i] == 'e' || word[i] == 'E')) {
    ++i;
    if (i < word.size() && (word[i] == '+' || word[i] == '-')) ++i;
    const size_t exponent = i;
    while (i < word.size() && isDigit(static_cast<unsigned char>(word[i]))) ++i;
    if (i == exponent) return false;
  }
  if (i != word.size()) return false;
  // from_chars reads no '+'; the sign does not change finiteness.
  const char* first = word.data() + (word[0] == '+' ? 1 : 0);
  const char* last = word.data() + word.size();
  double value = 0.0;
  const auto [ptr, error] = std::from_chars(first, last, value);
  if (error != std::errc() || ptr != last || !std::isfinite(value)) return false;
  // Assimp reads floats: a value beyond the float range becomes infinite there.
  if (std::fabs(value) > 3.0e38) return false;
  *out = value;
  return true;
}

void appendUtf8(uint32_t code, std::string* out) {
  if (code < 0x80) {
    out->push_back(static_cast<char>(code));
  } else if (code < 0x800) {
    out->push_back(static_cast<char>(0xc0 | (code >> 6)));
    out->push_back(static_cast<char>(0x80 | (code & 0x3f)));
  } else if (code < 0x10000) {
    out->push_back(static_cast<char>(0xe0 | (code >> 12)));
    out->push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3f)));
    out->push_back(static_cast<char>(0x80 | (code & 0x3f)));
  } else {
    out->push_back(static_cast<char>(0xf0 | (code >> 18)));
    out->push_back(static_cast<char>(0x80 | ((code >> 12) & 0x3f)));
    out->push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3f)));
    out->push_back(static_cast<char>(0x80 | (code & 0x3f)));
  }
}

// Decodes `raw` as pugixml does with parse_escapes and parse_eol (text) or parse_wconv_attribute
// (attributes): the five predefined entities and numeric references are replaced, anything else
// after an '&' stays as written; line ends become '\n' in text, and tabs and line ends one space
// in attributes. False for a numeric reference to NUL (which would cut Assimp's C string short)
// or past U+10FFFF.
bool decode(std::string_view raw, bool attribute, std::string* out, bool* had_reference) {
  static const std::pair<std::string_view, char> kEntities[] = {
      {"lt;", '<'}, {"gt;", '>'}, {"amp;", '&'}, {"quot;", '"'}, {"apos;", '\''}};
  out->clear();
  out->reserve(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) {
    const char c = raw[i];
    if (c == '&') {
      *had_reference = true;
      const std::string_view rest = raw.substr(i + 1);
      bool replaced = false;
      for (const auto& [name, value] : kEntities) {
        if (rest.substr(0, name.size()) == name) {
          out->push_back(value);
          i += name.size();
          replaced = true;
          break;
        }
      }
      if (replaced) continue;
      if (!rest.empty() && rest[0] == '#') {
        const bool hex = rest.size() > 1 && rest[1] == 'x';
        size_t j = hex ? 2 : 1;
        uint32_t code = 0;
        size_t digits = 0;
        for (; j < rest.size(); ++j, ++digits) {
          const unsigned char d = static_cast<unsigned char>(rest[j]);
          uint32_t v;
          if (isDigit(d)) {
            v = d - '0';
          } else if (hex && d >= 'a' && d <= 'f') {
            v = d - 'a' + 10;
          } else if (hex && d >= 'A' && d <= 'F') {
            v = d - 'A' + 10;
          } else {
            break;
          }
          code = code * (hex ? 16 : 10) + v;
          if (code > 0x10ffff) return false;
        }
        if (digits > 0 && j < rest.size() && rest[j] == ';') {
          if (code == 0) return false;
          appendUtf8(code, out);
          i += j + 1;
          continue;
        }
      }
      out->push_back('&');
      continue;
    }
    if (c == '\r') {
      out->push_back(attribute ? ' ' : '\n');
      if (i + 1 < raw.size() && raw[i + 1] == '\n') ++i;
    } else if (attribute && (c == '\n' || c == '\t')) {
      out->push_back(' ');
    } else {
      out->push_back(c);
    }
  }
  return true;
}

class ColladaChecker {
 public:
  ColladaChecker(const char* data, size_t size) : data_(data, size) {}

  std::string run() {
    if (const void* nul = std::memchr(data_.data(), 0, data_.size()); nul != nullptr)
      return "a NUL byte at offset " +
             std::to_string(static_cast<const char*>(nul) - data_.data()) +
             " (a Collada file is text)";
    if (std::string p = readXml(); !p.empty()) return p;
    using Step = std::string (ColladaChecker::*)();
    for (const Step check :
         {&ColladaChecker::checkIds, &ColladaChecker::checkUnsupported, &ColladaChecker::readArrays,
          &ColladaChecker::readAccessors, &ColladaChecker::readNodes,
          &ColladaChecker::checkNodeInstances, &ColladaChecker::checkGeometries,
          &ColladaChecker::checkControllers, &ColladaChecker::checkAnimations,
          &ColladaChecker::checkMaterialBindings}) {
      if (std::string p = (this->*check)(); !p.empty()) return p;
    }
    return {};
  }

 private:
  struct ArrayData {
    size_t element = 0;
    bool names = false;  // Name_array / IDREF_array
    uint64_t count = 0;
    std::vector<double> values;
    std::vector<std::string> strings;
  };
  struct AccessorData {
    size_t element = 0;
    const ArrayData* array = nullptr;
    std::string source_id;
    uint64_t count = 0, offset = 0, stride = 1;
    uint64_t values_per_element = 0;  // Assimp's mSize: 16 per float4x4 param, 1 per other type
  };
  enum class Values { kNumbers, kNames };

  // --- messages -----------------------------------------------------------------------------

  size_t lineOf(size_t offset) const {
    return 1 + static_cast<size_t>(std::count(data_.begin(), data_.begin() + offset, '\n'));
  }
  std::string lineAt(size_t offset) const { return "line " + std::to_string(lineOf(offset)); }
  // "line 12: <accessor>" or "line 12: <source id='x'>".
  std::string at(size_t e) const {
    const Element& el = elements_[e];
    std::string s = lineAt(el.offset) + ": <" + std::string(el.name);
    if (const std::string* id = el.attribute("id")) s += " id='" + *id + "'";
    return s + ">";
  }

  // --- XML ----------------------------------------------------------------------------------

  bool startsWith(size_t i, std::string_view prefix) const {
    return data_.substr(i, prefix.size()) == prefix;
  }
  size_t readName(size_t i) const {
    if (i >= data_.size() || !isNameStart(static_cast<unsigned char>(data_[i]))) return i;
    ++i;
    while (i < data_.size() && isNameChar(static_cast<unsigned char>(data_[i]))) ++i;
    return i;
  }
  size_t skipSpace(size_t i) const {
    while (i < data_.size() && isXmlSpace(data_[i])) ++i;
    return i;
  }

  std::string readXml() {
    std::vector<size_t> open;
    size_t i = startsWith(0, "\xef\xbb\xbf") ? 3 : 0;
    size_t roots = 0;
    while (i < data_.size()) {
      if (data_[i] != '<') {
        size_t next = data_.find('<', i);
        if (next == std::string_view::npos) next = data_.size();
        const std::string_view raw = data_.substr(i, next - i);
        if (!isBlank(raw)) {
          if (open.empty()) return lineAt(i) + ": text outside the root element";
          Element& e = elements_[open.back()];
          if (!e.has_text) {
            if (!decode(raw, false, &e.text, &e.text_has_reference))
              return lineAt(i) + ": a character reference to NUL or past U+10FFFF";
            e.has_text = true;
          }
        }
        i = next;
        continue;
      }
      if (startsWith(i, "<?")) {
        const size_t close = data_.find("?>", i + 2);
        if (close == std::string_view::npos) return lineAt(i) + ": unterminated '<?'";
        i = close + 2;
        continue;
      }
      if (startsWith(i, "<!--")) {
        const size_t close = data_.find("-->", i + 4);
        if (close == std::string_view::npos) return lineAt(i) + ": unterminated comment";
        i = close + 3;
        continue;
      }
      if (startsWith(i, "<![CDATA[")) {
        const size_t close = data_.find("]]>", i + 9);
        if (close == std::string_view::npos) return lineAt(i) + ": unterminated CDATA section";
        if (open.empty()) return lineAt(i) + ": CDATA outside the root element";
        Element& e = elements_[open.back()];
        if (!e.has_text) {
          // CDATA holds no references; its line ends are normalised like text's.
          const std::string_view raw = data_.substr(i + 9, close - i - 9);
          for (size_t k = 0; k < raw.size(); ++k) {
            if (raw[k] == '\r' && k + 1 < raw.size() && raw[k + 1] == '\n') continue;
            e.text.push_back(raw[k] == '\r' ? '\n' : raw[k]);
          }
          e.has_text = true;
        }
        i = close + 3;
        continue;
      }
      if (startsWith(i, "<!"))
        return lineAt(i) + ": a '<!' declaration (DOCTYPE), which the Collada check does not read";
      if (startsWith(i, "</")) {
        const size_t name_end = readName(i + 2);
        const std::string_view name = data_.substr(i + 2, name_end - i - 2);
        const size_t close = skipSpace(name_end);
        if (name.empty() || close >= data_.size() || data_[close] != '>')
          return lineAt(i) + ": malformed end tag";
        if (open.empty() || elements_[open.back()].name != name)
          return lineAt(i) + ": </" + std::string(name) + "> closes no open element of that name";
        elements_[open.back()].end = elements_.size();
        open.pop_back();
        i = close + 1;
        continue;
      }
      // A start tag.
      const size_t name_end = readName(i + 1);
      if (name_end == i + 1) return lineAt(i) + ": '<' starts no element name";
      if (open.size() >= kMaxDepth)
        return lineAt(i) + ": elements nested deeper than " + std::to_string(kMaxDepth);
      if (open.empty() && ++roots > 1) return lineAt(i) + ": a second root element";
      Element e;
      e.name = data_.substr(i + 1, name_end - i - 1);
      e.offset = i;
      e.parent = open.empty() ? kNone : open.back();
      size_t j = name_end;
      bool self_closing = false;
      while (true) {
        const size_t k = skipSpace(j);
        if (k >= data_.size()) return lineAt(i) + ": unterminated start tag";
        if (data_[k] == '>') {
          j = k + 1;
          break;
        }
        if (data_[k] == '/') {
          if (k + 1 >= data_.size() || data_[k + 1] != '>') return lineAt(i) + ": malformed tag";
          self_closing = true;
          j = k + 2;
          break;
        }
        if (k == j) return lineAt(i) + ": attributes must be separated by spaces";
        const size_t attr_end = readName(k);
        if (attr_end == k) return lineAt(i) + ": malformed attribute";
        const std::string_view attr = data_.substr(k, attr_end - k);
        size_t eq = skipSpace(attr_end);
        if (eq >= data_.size() || data_[eq] != '=')
          return lineAt(i) + ": attribute '" + std::string(attr) + "' has no value";
        const size_t quote_at = skipSpace(eq + 1);
        if (quote_at >= data_.size() || (data_[quote_at] != '"' && data_[quote_at] != '\''))
          return lineAt(i) + ": attribute '" + std::string(attr) + "' is not quoted";
        const size_t close = data_.find(data_[quote_at], quote_at + 1);
        if (close == std::string_view::npos) return lineAt(i) + ": unterminated attribute value";
        if (e.attribute(attr) != nullptr)
          return lineAt(i) + ": attribute '" + std::string(attr) + "' given twice";
        std::string value;
        bool ignored = false;
        if (!decode(data_.substr(quote_at + 1, close - quote_at - 1), true, &value, &ignored))
          return lineAt(i) + ": a character reference to NUL or past U+10FFFF";
        e.attributes.emplace_back(attr, std::move(value));
        j = close + 1;
      }
      elements_.push_back(std::move(e));
      if (self_closing) {
        elements_.back().end = elements_.size();
      } else {
        open.push_back(elements_.size() - 1);
      }
      i = j;
    }
    if (!open.empty()) return at(open.back()) + " is not closed";
    if (elements_.empty()) return "no XML element";
    if (elements_[0].name != "COLLADA")
      return "the root element is <" + std::string(elements_[0].name) + ">, not <COLLADA>";
    return {};
  }

  // --- helpers over the element tree --------------------------------------------------------

  // Direct children of `e` named `name` (all of them if name is empty).
  std::vector<size_t> children(size_t e, std::string_view name = {}) const {
    std::vector<size_t> out;
    for (size_t c = e + 1; c < elements_[e].end; c = elements_[c].end)
      if (name.empty() || elements_[c].name == name) out.push_back(c);
    return out;
  }
  // Descendants of `e` named `name`, in document order (Assimp's XmlNodeIterator).
  std::vector<size_t> descendants(size_t e, std::string_view name) const {
    std::vector<size_t> out;
    for (size_t d = e + 1; d < elements_[e].end; ++d)
      if (elements_[d].name == name) out.push_back(d);
    return out;
  }
  bool hasAncestor(size_t e, std::string_view name) const {
    for (size_t a = elements_[e].parent; a != kNone; a = elements_[a].parent)
      if (elements_[a].name == name) return true;
    return false;
  }
  std::string attributeOr(size_t e, std::string_view name) const {
    const std::string* v = elements_[e].attribute(name);
    return v == nullptr ? std::string() : *v;
  }

  // A count, stride, offset or set attribute; `fallback` if absent. Assimp reads these with
  // pugixml's as_int / as_uint (signs, hex prefixes and trailing junk accepted, overflow
  // saturated); only a plain decimal number below 2^31 is accepted here.
  std::string number(size_t e, std::string_view name, uint64_t fallback, uint64_t* out) const {
    const std::string* v = elements_[e].attribute(name);
    if (v == nullptr) {
      *out = fallback;
      return {};
    }
    if (!parseUnsigned(*v, out))
      return at(e) + ": " + std::string(name) + " '" + *v + "' is not a decimal number below 2^31";
    return {};
  }

  // The id a '#id' reference names; a problem if `reference` is not of that form.
  std::string localId(size_t e, std::string_view attribute_name, const std::string& reference,
                      std::string* id) const {
    if (reference.size() < 2 || reference[0] != '#')
      return at(e) + ": " + std::string(attribute_name) + " '" + reference +
             "' is not a '#id' reference";
    *id = reference.substr(1);
    return {};
  }

  // The accessor of the source `reference` names, holding `values`, each element of which Assimp
  // reads `width` values of (so width must fit in the stride).
  std::string useSource(size_t user, const std::string& reference, Values values, uint64_t width,
                        const AccessorData** out) const {
    std::string id;
    if (std::string p = localId(user, "source", reference, &id); !p.empty()) return p;
    const auto it = accessors_.find(id);
    if (it == accessors_.end())
      return at(user) + ": source '" + id + "' is not a <source> with an accessor";
    const AccessorData& a = it->second;
    if (a.array->names != (values == Values::kNames))
      return at(user) + ": source '" + id + "' holds " + (a.array->names ? "names" : "numbers") +
             ", " + (values == Values::kNames ? "names" : "numbers") + " are needed";
    if (width > a.stride)
      return at(user) + ": source '" + id + "' has stride " + std::to_string(a.stride) + ", " +
             std::to_string(width) + " values are read per element";
    *out = &a;
    return {};
  }

  // --- the document ---------------------------------------------------------------------------

  std::string checkIds() {
    for (size_t e = 0; e < elements_.size(); ++e) {
      const std::string* id = elements_[e].attribute("id");
      if (id == nullptr) continue;
      const auto [it, inserted] = ids_.emplace(*id, e);
      if (!inserted)
        return at(e) + ": id '" + *id + "' is also the id of the element on " +
               lineAt(elements_[it->second].offset);
    }
    return {};
  }

  std::string checkUnsupported() {
    for (size_t e = 0; e < elements_.size(); ++e) {
      const std::string_view name = elements_[e].name;
      if (name == "hex")
        return at(e) + ": embedded <hex> images are not supported (Assimp 5.2 reads past them)";
      // Assimp 5.2 asserts that an image path is not empty after it strips "file://".
      if ((name == "init_from" || (name == "ref" && hasAncestor(e, "init_from"))) &&
          (elements_[e].text.empty() || elements_[e].text == "file://"))
        return at(e) + ": an empty image path";
      if (name == "morph" || (name == "targets" && hasAncestor(e, "controller")))
        return at(e) + ": morph controllers are not supported (Assimp 5.2 reads them unsafely)";
    }
    return {};
  }

  // float_array, Name_array, IDREF_array: Assimp reads `count` values (reserving them first),
  // whatever the text holds.
  std::string readArrays() {
    for (size_t e = 0; e < elements_.size(); ++e) {
      const Element& el = elements_[e];
      const bool names = el.name == "Name_array" || el.name == "IDREF_array";
      if (!names && el.name != "float_array") continue;
      const std::string* id = el.attribute("id");
      if (id == nullptr || id->empty()) return at(e) + ": an array without an id";
      ArrayData array;
      array.element = e;
      array.names = names;
      if (std::string p = number(e, "count", 0, &array.count); !p.empty()) return p;
      if (el.text_has_reference)
        return at(e) + ": a character reference among the values, which the check does not read";
      const std::vector<std::string_view> words = splitWords(el.text);
      if (words.size() < array.count)
        return at(e) + ": count " + std::to_string(array.count) + " but " +
               std::to_string(words.size()) + " values";
      for (size_t k = 0; k < array.count; ++k) {
        if (names) {
          // Assimp splits names on space, tab, line ends, NUL and form feed, but skips only the
          // first four between them.
          for (const char c : words[k])
            if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
              return at(e) + ": a control character in name " + std::to_string(k);
          array.strings.emplace_back(words[k]);
        } else {
          double value = 0.0;
          if (!parseFinite(words[k], &value))
            return at(e) + ": value " + std::to_string(k) + " '" + std::string(words[k]) +
                   "' is not a finite float";
          array.values.push_back(value);
        }
      }
      arrays_.emplace(*id, std::move(array));
    }
    return {};
  }

  // Assimp files each <source>'s accessor (the first <accessor> of any <technique_common> inside
  // it) under the source's id, and reads element i as `offset + i * stride + k`.
  std::string readAccessors() {
    std::map<size_t, size_t> accessor_of_source;
    for (size_t e = 0; e < elements_.size(); ++e) {
      const Element& el = elements_[e];
      if (el.name == "source" && hasAncestor(e, "source"))
        return at(e) + ": a <source> inside a <source>";
      if (el.name != "accessor") continue;
      const size_t technique = el.parent;
      if (technique == kNone || elements_[technique].name != "technique_common" ||
          elements_[technique].parent == kNone ||
          elements_[elements_[technique].parent].name != "source")
        return at(e) + ": an <accessor> outside <source><technique_common>";
      const size_t source = elements_[technique].parent;
      const std::string* source_id = elements_[source].attribute("id");
      if (source_id == nullptr || source_id->empty())
        return at(source) + ": a <source> with an accessor but no id";
      if (!accessor_of_source.emplace(source, e).second)
        return at(source) + ": more than one <accessor>";

      AccessorData a;
      a.element = e;
      a.source_id = *source_id;
      std::string array_id;
      if (std::string p = localId(e, "source", attributeOr(e, "source"), &array_id); !p.empty())
        return p;
      const auto array = arrays_.find(array_id);
      if (array == arrays_.end())
        return at(e) + ": of source '" + a.source_id + "' reads '" + array_id +
               "', which is no float_array, Name_array or IDREF_array";
      a.array = &array->second;
      if (std::string p = number(e, "count", 0, &a.count); !p.empty()) return p;
      if (std::string p = number(e, "offset", 0, &a.offset); !p.empty()) return p;
      if (std::string p = number(e, "stride", 1, &a.stride); !p.empty()) return p;
      uint64_t params = 0;
      for (const size_t param : descendants(e, "param")) {
        ++params;
        if (const std::string* type = elements_[param].attribute("type"))
          a.values_per_element += *type == "float4x4" ? 16 : 1;
      }
      const auto what = [&] { return at(e) + " of source '" + a.source_id + "'"; };
      if (a.stride == 0) return what() + ": stride 0";
      if (params > a.stride || a.values_per_element > a.stride)
        return what() + ": " + std::to_string(params) + " params of " +
               std::to_string(a.values_per_element) + " values in a stride of " +
               std::to_string(a.stride);
      const uint64_t reach = a.offset + a.count * a.stride;
      if (reach > a.array->count)
        return what() + ": count " + std::to_string(a.count) + " x stride " +
               std::to_string(a.stride) + " + offset " + std::to_string(a.offset) + " = " +
               std::to_string(reach) + " values, but array '" + array_id + "' holds " +
               std::to_string(a.array->count);
      accessors_.emplace(a.source_id, std::move(a));
    }
    return {};
  }

  std::string readNodes() {
    for (size_t e = 0; e < elements_.size(); ++e) {
      if (elements_[e].name != "node") continue;
      if (const std::string* v = elements_[e].attribute("id")) node_ids_.insert(*v);
      if (const std::string* v = elements_[e].attribute("name")) node_names_.insert(*v);
      if (const std::string* v = elements_[e].attribute("sid")) node_sids_.insert(*v);
    }
    return {};
  }

  // Assimp 5.2 builds an instanced node's subtree again wherever an <instance_node> names it
  // (found by id among the visual scenes and library nodes, else by name or id in the scene),
  // recursively: a cycle recurses until the stack overflows, and chains of instances multiply
  // the tree. Every node or visual scene an instance may name counts as its child here.
  std::string checkNodeInstances() {
    bool instancing = false;
    std::map<std::string, std::vector<size_t>> candidates;  // what a url may name
    size_t nodes = 0;
    for (size_t e = 0; e < elements_.size(); ++e) {
      const std::string_view name = elements_[e].name;
      if (name == "instance_node") instancing = true;
      if (name != "node" && name != "visual_scene") continue;
      ++nodes;
      if (const std::string* id = elements_[e].attribute("id")) candidates[*id].push_back(e);
      const std::string* node_name = elements_[e].attribute("name");
      if (name == "node" && node_name != nullptr) candidates[*node_name].push_back(e);
    }
    if (!instancing) return {};
    const auto edges = [&](size_t e) {
      std::vector<size_t> out;
      for (const size_t c : children(e)) {
        if (elements_[c].name == "node") out.push_back(c);
        if (elements_[c].name != "instance_node") continue;
        const std::string url = attributeOr(c, "url");
        if (url.empty() || url[0] != '#') continue;  // Assimp logs and skips it
        const auto it = candidates.find(url.substr(1));
        if (it == candidates.end()) continue;
        for (const size_t target : it->second) out.push_back(target);
      }
      return out;
    };
    // Nodes in the built tree, saturated at the limit: instancing may at most reach the size
    // the file's own nodes have, or 100000 nodes (each aiNode holds a 1 KB name).
    const uint64_t limit = std::max<uint64_t>(100000, nodes);
    enum : char { kNew, kOpen, kDone };
    std::vector<char> state(elements_.size(), kNew);
    std::vector<uint64_t> size(elements_.size(), 0);
    for (size_t root = 0; root < elements_.size(); ++root) {
      if (elements_[root].name != "visual_scene" && elements_[root].name != "node") continue;
      if (state[root] != kNew) continue;
      // Depth-first without recursion: an instance chain can be as long as the file.
      std::vector<std::pair<size_t, std::vector<size_t>>> stack;
      stack.emplace_back(root, edges(root));
      state[root] = kOpen;
      while (!stack.empty()) {
        auto& [e, pending] = stack.back();
        if (!pending.empty()) {
          const size_t next = pending.back();
          pending.pop_back();
          if (state[next] == kOpen)
            return at(next) + ": node instancing makes a cycle through this element";
          if (state[next] == kNew) {
            state[next] = kOpen;
            stack.emplace_back(next, edges(next));
          }
          continue;
        }
        uint64_t total = 1;
        for (const size_t c : edges(e)) total = std::min(limit + 1, total + size[c]);
        if (total > limit)
          return at(e) + ": node instancing builds more than " + std::to_string(limit) + " nodes";
        size[e] = total;
        state[e] = kDone;
        stack.pop_back();
      }
    }
    return {};
  }

  // --- geometry -------------------------------------------------------------------------------

  static bool isPrimitive(std::string_view name) {
    return name == "triangles" || name == "lines" || name == "linestrips" || name == "polygons" ||
           name == "polylist" || name == "trifans" || name == "tristrips";
  }
  // Assimp's input semantics; others are ignored (and take no index offset).
  static bool isKnownSemantic(std::string_view s) {
    return s == "POSITION" || s == "TEXCOORD" || s == "NORMAL" || s == "COLOR" || s == "VERTEX" ||
           s == "BINORMAL" || s == "TEXBINORMAL" || s == "TANGENT" || s == "TEXTANGENT";
  }

  struct MeshVertices {
    std::string id;
    uint64_t count = 0;        // the POSITION accessor's count: the vertices a skin weights
    uint64_t least_count = 0;  // the smallest count of its inputs: what a VERTEX index may reach
  };

  // An <input> of <vertices> or of a primitive list, other than VERTEX: its accessor, of
  // numbers, read through Assimp's four component sub-offsets (inside the stride, checked with
  // the accessor) or, for a colour, through one per value of an element (at most four).
  std::string useDataInput(size_t input, const std::string& semantic,
                           const AccessorData** out) const {
    if (std::string p = useSource(input, attributeOr(input, "source"), Values::kNumbers, 1, out);
        !p.empty())
      return p;
    if (semantic == "COLOR" && (*out)->values_per_element > 4)
      return at(input) + ": a COLOR source of " + std::to_string((*out)->values_per_element) +
             " values per element (at most 4)";
    return {};
  }

  std::string checkVertices(size_t vertices, MeshVertices* out) const {
    const std::string* id = elements_[vertices].attribute("id");
    if (id == nullptr || id->empty()) return at(vertices) + ": <vertices> without an id";
    out->id = *id;
    const std::vector<size_t> inputs = children(vertices);
    bool have_position = false;
    for (size_t k = 0; k < inputs.size(); ++k) {
      const size_t input = inputs[k];
      if (elements_[input].name != "input")
        return at(input) + ": only <input> may be inside <vertices>";
      const std::string semantic = attributeOr(input, "semantic");
      if (!isKnownSemantic(semantic)) continue;
      // Assimp pads the other streams to the positions read so far: a stream before the first
      // position pads by -1 elements.
      if ((semantic == "POSITION") != (k == 0) || semantic == "VERTEX")
        return at(input) + ": <vertices> must hold one POSITION input, first";
      const AccessorData* accessor = nullptr;
      if (std::string p = useDataInput(input, semantic, &accessor); !p.empty()) return p;
      if (semantic == "POSITION") {
        have_position = true;
        out->count = accessor->count;
        out->least_count = accessor->count;
      }
      out->least_count = std::min(out->least_count, accessor->count);
    }
    if (!have_position) return at(vertices) + ": <vertices> must hold one POSITION input, first";
    return {};
  }

  struct Channel {
    size_t input;
    uint64_t offset;
    uint64_t count;  // elements of the accessor; the vertex count for VERTEX
    bool vertex;
  };

  // One <triangles>, <polylist>, ... as Assimp reads it: every <input>, <vcount> and <p> in its
  // subtree, in document order.
  std::string checkPrimitives(size_t list, const MeshVertices* vertices) const {
    const std::string_view type = elements_[list].name;
    uint64_t count = 0;
    if (std::string p = number(list, "count", 0, &count); !p.empty()) return p;
    std::vector<Channel> channels;
    std::vector<uint64_t> vcount;
    bool have_vcount = false;
    std::vector<size_t> lists;  // the <p> elements
    for (size_t d = list + 1; d < elements_[list].end; ++d) {
      const std::string_view name = elements_[d].name;
      if (name == "extra" || name == "ph") continue;
      if (name == "input") {
        if (!lists.empty()) return at(d) + ": an <input> after a <p>";
        const std::string semantic = attributeOr(d, "semantic");
        std::string ignored;
        if (std::string p = localId(d, "source", attributeOr(d, "source"), &ignored); !p.empty())
          return p;
        if (!isKnownSemantic(semantic)) continue;
        Channel channel{d, 0, 0, semantic == "VERTEX"};
        if (std::string p = number(d, "offset", 0, &channel.offset); !p.empty()) return p;
        if (channel.offset > 1023) return at(d) + ": offset beyond 1023";
        if (semantic == "TEXCOORD" || semantic == "COLOR") {
          uint64_t set = 0;
          if (std::string p = number(d, "set", 0, &set); !p.empty()) return p;
        }
        if (semantic == "POSITION")
          return at(d) + ": POSITION belongs in <vertices>, inputs here name it through VERTEX";
        if (channel.vertex) {
          if (vertices == nullptr)
            return at(d) + ": a VERTEX input, but the mesh has no <vertices> before it";
          if (attributeOr(d, "source") != "#" + vertices->id)
            return at(d) + ": the VERTEX input must name the mesh's <vertices> '" + vertices->id +
                   "'";
          channel.count = vertices->least_count;
        } else {
          const AccessorData* accessor = nullptr;
          if (std::string p = useDataInput(d, semantic, &accessor); !p.empty()) return p;
          channel.count = accessor->count;
        }
        channels.push_back(channel);
      } else if (name == "vcount") {
        if (type != "polylist") return at(d) + ": a <vcount> in <" + std::string(type) + ">";
        if (have_vcount) return at(d) + ": a second <vcount>";
        if (!lists.empty()) return at(d) + ": <vcount> after <p>";
        have_vcount = true;
        if (elements_[d].text_has_reference) return at(d) + ": a character reference";
        for (const std::string_view word : splitWords(elements_[d].text)) {
          uint64_t v = 0;
          if (!parseUnsigned(word, &v))
            return at(d) + ": '" + std::string(word) + "' is not a vertex count";
          if (v == 0) return at(d) + ": a polygon of 0 vertices";
          vcount.push_back(v);
        }
        if (vcount.size() != count)
          return at(d) + ": " + std::to_string(vcount.size()) + " vertex counts for count " +
                 std::to_string(count);
      } else if (name == "p") {
        lists.push_back(d);
      } else {
        // Assimp throws on these; refused here so that nothing below has to guess.
        return at(d) + ": unexpected <" + std::string(name) + "> in <" + std::string(type) + ">";
      }
    }
    const auto what = [&] { return at(list); };
    if (lists.empty()) {
      // Assimp asserts that it read `count` primitives.
      if (count > 0 && (type == "triangles" || type == "polylist" || type == "polygons"))
        return what() + ": count " + std::to_string(count) + " but no <p>";
      return {};
    }
    if (count == 0) return what() + ": count 0 but a <p>";
    uint64_t offsets = 1;
    size_t vertex_inputs = 0;
    for (const Channel& c : channels) {
      offsets = std::max(offsets, c.offset + 1);
      if (c.vertex) ++vertex_inputs;
    }
    if (vertex_inputs != 1) return what() + ": needs exactly one VERTEX input";
    if (type == "polylist" && !have_vcount) return what() + ": a <polylist> without <vcount>";
    const bool one_list = type == "triangles" || type == "polylist" || type == "lines";
    if (one_list && lists.size() != 1) return what() + ": more than one <p>";
    if (type == "polygons" && lists.size() != count)
      return what() + ": count " + std::to_string(count) + " but " + std::to_string(lists.size()) +
             " <p>";
    uint64_t expected = 0;
    if (type == "triangles") expected = 3 * count;
    if (type == "lines") expected = 2 * count;
    if (type == "polylist")
      for (const uint64_t v : vcount) expected += v;
    const uint64_t least = type == "linestrips" ? 2 : 3;
    for (const size_t p : lists) {
      if (elements_[p].text_has_reference) return at(p) + ": a character reference";
      const std::vector<std::string_view> words = splitWords(elements_[p].text);
      if (one_list && words.size() != expected * offsets)
        return at(p) + ": " + std::to_string(words.size()) + " indices, " +
               std::to_string(expected) + " vertices of " + std::to_string(offsets) +
               " indices each expected";
      if (words.size() % offsets != 0)
        return at(p) + ": " + std::to_string(words.size()) + " indices, not a multiple of " +
               std::to_string(offsets) + " per vertex";
      if (!one_list && words.size() / offsets < least)
        return at(p) + ": fewer than " + std::to_string(least) + " vertices";
      for (size_t k = 0; k < words.size(); ++k) {
        uint64_t index = 0;
        if (!parseUnsigned(words[k], &index))
          return at(p) + ": index " + std::to_string(k) + " '" + std::string(words[k]) +
                 "' is not a non-negative integer";
        for (const Channel& c : channels) {
          if (c.offset == k % offsets && index >= c.count)
            return at(p) + ": index " + std::to_string(k) + " is " + std::to_string(index) +
                   ", past the " + std::to_string(c.count) + " elements of input " +
                   attributeOr(c.input, "semantic") + " (" + lineAt(elements_[c.input].offset) +
                   ")";
        }
      }
    }
    return {};
  }

  std::string checkGeometries() {
    for (size_t g = 0; g < elements_.size(); ++g) {
      if (elements_[g].name != "geometry") continue;
      const std::vector<size_t> meshes = children(g, "mesh");
      if (meshes.size() > 1) return at(g) + ": more than one <mesh>";
      MeshVertices vertices;
      bool have_vertices = false;
      if (!meshes.empty()) {
        const size_t mesh = meshes[0];
        for (size_t d = mesh + 1; d < elements_[mesh].end; ++d) {
          const std::string_view name = elements_[d].name;
          if (name == "vertices") {
            if (have_vertices) return at(d) + ": a second <vertices> in the mesh";
            if (std::string p = checkVertices(d, &vertices); !p.empty()) return p;
            have_vertices = true;
          } else if (isPrimitive(name)) {
            if (std::string p = checkPrimitives(d, have_vertices ? &vertices : nullptr); !p.empty())
              return p;
          }
        }
      }
      if (const std::string* id = elements_[g].attribute("id"))
        geometry_vertices_[*id] = have_vertices ? vertices.count : 0;
    }
    return {};
  }

  // --- skins ----------------------------------------------------------------------------------

  // Joint names resolve to nodes the way Assimp looks them up: by name or id, then by sid.
  bool namesNode(const std::string& joint, bool idref) const {
    if (idref) return node_ids_.count(joint) > 0;
    return node_ids_.count(joint) > 0 || node_names_.count(joint) > 0 ||
           node_sids_.count(joint) > 0;
  }

  std::string checkControllers() {
    for (size_t c = 0; c < elements_.size(); ++c) {
      if (elements_[c].name != "controller") continue;
      const std::vector<size_t> skins = descendants(c, "skin");
      const std::vector<size_t> joints = descendants(c, "joints");
      const std::vector<size_t> weights = descendants(c, "vertex_weights");
      if (skins.size() != 1 || joints.size() != 1 || weights.size() != 1)
        return at(c) +
               ": a controller needs one <skin> with one <joints> and one "
               "<vertex_weights>";
      std::string mesh_id;
      if (std::string p = localId(skins[0], "source", attributeOr(skins[0], "source"), &mesh_id);
          !p.empty())
        return p;
      const auto mesh = geometry_vertices_.find(mesh_id);
      if (mesh == geometry_vertices_.end())
        return at(skins[0]) + ": the skin's source '" + mesh_id + "' is not a <geometry>";

      std::string joint_source, matrix_source;
      for (const size_t input : children(joints[0], "input")) {
        const std::string semantic = attributeOr(input, "semantic");
        std::string* slot = semantic == "JOINT"             ? &joint_source
                            : semantic == "INV_BIND_MATRIX" ? &matrix_source
                                                            : nullptr;
        if (slot == nullptr) return at(input) + ": unknown <joints> input '" + semantic + "'";
        *slot = attributeOr(input, "source");
      }
      const AccessorData* names = nullptr;
      const AccessorData* matrices = nullptr;
      if (std::string p = useSource(joints[0], joint_source, Values::kNames, 1, &names); !p.empty())
        return p;
      if (std::string p = useSource(joints[0], matrix_source, Values::kNumbers, 16, &matrices);
          !p.empty())
        return p;
      if (matrices->count < names->count)
        return at(joints[0]) + ": " + std::to_string(names->count) + " joints but " +
               std::to_string(matrices->count) + " inverse bind matrices";
      const bool idref = elements_[names->array->element].name == "IDREF_array";
      for (uint64_t j = 0; j < names->count; ++j) {
        const std::string& joint = names->array->strings[names->offset + j * names->stride];
        if (!namesNode(joint, idref))
          return at(names->array->element) + ": joint " + std::to_string(j) + " '" + joint +
                 "' is no node's " + (idref ? "id" : "id, name or sid");
      }

      const size_t vw = weights[0];
      uint64_t vertex_count = 0;
      if (std::string p = number(vw, "count", 0, &vertex_count); !p.empty()) return p;
      if (vertex_count != mesh->second)
        return at(vw) + ": count " + std::to_string(vertex_count) + ", but mesh '" + mesh_id +
               "' has " + std::to_string(mesh->second) + " vertices";
      const AccessorData* weight_values = nullptr;
      bool have_joint_input = false;
      for (const size_t input : children(vw, "input")) {
        const std::string semantic = attributeOr(input, "semantic");
        uint64_t offset = 0;
        if (std::string p = number(input, "offset", 0, &offset); !p.empty()) return p;
        if (semantic == "JOINT") {
          if (attributeOr(input, "source") != joint_source)
            return at(input) + ": must name the <joints>' JOINT source '" + joint_source + "'";
          if (offset != 0) return at(input) + ": the JOINT input must have offset 0";
          have_joint_input = true;
        } else if (semantic == "WEIGHT") {
          if (offset != 1) return at(input) + ": the WEIGHT input must have offset 1";
          if (std::string p = useSource(input, attributeOr(input, "source"), Values::kNumbers, 1,
                                        &weight_values);
              !p.empty())
            return p;
        } else {
          return at(input) + ": unknown <vertex_weights> input '" + semantic + "'";
        }
      }
      if (!have_joint_input || weight_values == nullptr)
        return at(vw) + ": needs a JOINT and a WEIGHT input";
      const std::vector<size_t> vcounts = children(vw, "vcount");
      const std::vector<size_t> vs = children(vw, "v");
      if (vertex_count == 0) continue;
      if (vcounts.size() != 1 || vs.size() != 1 || vs[0] < vcounts[0])
        return at(vw) + ": needs one <vcount>, then one <v>";
      if (elements_[vcounts[0]].text_has_reference || elements_[vs[0]].text_has_reference)
        return at(vw) + ": a character reference";
      const std::vector<std::string_view> counts = splitWords(elements_[vcounts[0]].text);
      if (counts.size() != vertex_count)
        return at(vcounts[0]) + ": " + std::to_string(counts.size()) +
               " influence counts for count " + std::to_string(vertex_count);
      uint64_t pairs = 0;
      for (const std::string_view word : counts) {
        uint64_t v = 0;
        if (!parseUnsigned(word, &v))
          return at(vcounts[0]) + ": '" + std::string(word) + "' is not an influence count";
        pairs += v;
      }
      const std::vector<std::string_view> indices = splitWords(elements_[vs[0]].text);
      if (indices.size() != 2 * pairs)
        return at(vs[0]) + ": " + std::to_string(indices.size()) + " indices, but <vcount> gives " +
               std::to_string(pairs) + " joint-weight pairs";
      for (size_t k = 0; k < indices.size(); ++k) {
        uint64_t index = 0;
        if (!parseUnsigned(indices[k], &index))
          return at(vs[0]) + ": '" + std::string(indices[k]) + "' is not an index";
        const bool joint = k % 2 == 0;
        const uint64_t limit = joint ? names->count : weight_values->count;
        if (index >= limit)
          return at(vs[0]) + ": " + (joint ? "joint" : "weight") + " index " +
                 std::to_string(index) + " (pair " + std::to_string(k / 2) + ") past the " +
                 std::to_string(limit) + (joint ? " joints" : " weights");
      }
    }
    return {};
  }

  // --- animations -----------------------------------------------------------------------------

  // A channel's target as Assimp reads it: "node/sid", "node/sid.X" (Y, Z, ANGLE) or
  // "node/sid(i)(j)"; the number of the first value the channel writes of the transform's 16.
  static bool parseTarget(const std::string& target, std::string* node, std::string* sid,
                          uint64_t* first_value) {
    const size_t slash = target.find('/');
    if (slash == std::string::npos || slash == 0) return false;
    if (target.find('/', slash + 1) != std::string::npos) return false;
    *node = target.substr(0, slash);
    const std::string rest = target.substr(slash + 1);
    const size_t cut = rest.find_first_of(".(");
    *sid = rest.substr(0, cut);
    *first_value = 0;
    if (cut == std::string::npos) return !sid->empty();
    const std::string sub = rest.substr(cut);
    if (sub[0] == '.') {
      static const char* const kComponents[] = {".X", ".Y", ".Z", ".ANGLE"};
      for (uint64_t k = 0; k < 4; ++k) {
        if (sub == kComponents[k]) {
          *first_value = k;
          return !sid->empty();
        }
      }
      return false;
    }
    if (sub.size() != 6 || sub[0] != '(' || sub[2] != ')' || sub[3] != '(' || sub[5] != ')' ||
        sub[1] < '0' || sub[1] > '3' || sub[4] < '0' || sub[4] > '3')
      return false;
    *first_value = static_cast<uint64_t>(sub[1] - '0') + 4 * static_cast<uint64_t>(sub[4] - '0');
    return !sid->empty();
  }

  // The transform element (<rotate>, <matrix>, ...) with this sid directly inside the node.
  size_t transformOf(const std::string& node_id, const std::string& sid) const {
    const auto it = ids_.find(node_id);
    if (it == ids_.end() || elements_[it->second].name != "node") return kNone;
    for (const size_t t : children(it->second)) {
      const std::string_view name = elements_[t].name;
      const bool transform = name == "matrix" || name == "rotate" || name == "translate" ||
                             name == "scale" || name == "skew" || name == "lookat";
      if (transform && attributeOr(t, "sid") == sid) return t;
    }
    return kNone;
  }

  std::string checkAnimations() {
    for (size_t a = 0; a < elements_.size(); ++a) {
      if (elements_[a].name != "animation") continue;
      // Every sampler with an id becomes a channel, targeting what its last <channel> says.
      std::map<std::string, std::string> target_of_sampler;
      for (const size_t channel : children(a, "channel")) {
        std::string source = attributeOr(channel, "source");
        if (!source.empty() && source[0] == '#') source.erase(0, 1);
        target_of_sampler[source] = attributeOr(channel, "target");
      }
      for (const size_t sampler : children(a, "sampler")) {
        const std::string* id = elements_[sampler].attribute("id");
        if (id == nullptr) continue;  // Assimp skips samplers without one
        const auto driven = target_of_sampler.find(*id);
        if (driven == target_of_sampler.end())
          return at(sampler) + ": no <channel> uses the sampler";
        const std::string& target = driven->second;
        std::string node, sid;
        uint64_t first_value = 0;
        if (!parseTarget(target, &node, &sid, &first_value) ||
            target.find("morph-weights") != std::string::npos)
          return at(sampler) + ": channel target '" + target +
                 "' is not 'node/sid', 'node/sid.X|Y|Z|ANGLE' or 'node/sid(i)(j)'";
        std::string times_ref, values_ref;
        for (const size_t input : children(sampler, "input")) {
          const std::string semantic = attributeOr(input, "semantic");
          if (semantic == "INPUT") times_ref = attributeOr(input, "source");
          if (semantic == "OUTPUT") values_ref = attributeOr(input, "source");
        }
        const AccessorData* times = nullptr;
        const AccessorData* values = nullptr;
        if (std::string p = useSource(sampler, times_ref, Values::kNumbers, 1, &times); !p.empty())
          return p;
        if (std::string p = useSource(sampler, values_ref, Values::kNumbers, 1, &values);
            !p.empty())
          return p;
        if (times->count == 0) return at(sampler) + ": no keys";
        if (times->count != values->count)
          return at(sampler) + ": " + std::to_string(times->count) + " key times but " +
                 std::to_string(values->count) + " values";
        // Assimp copies the output's values into the target's 16 transform values.
        if (first_value + values->values_per_element > 16)
          return at(sampler) + ": " + std::to_string(values->values_per_element) +
                 " values per key written from value " + std::to_string(first_value) +
                 " of a 16-value transform";
        const size_t transform = transformOf(node, sid);
        if (transform != kNone && elements_[transform].name == "rotate" && first_value == 3) {
          if (std::string p = checkAngleKeys(sampler, *times, *values); !p.empty()) return p;
        }
      }
    }
    return {};
  }

  // Assimp 5.2 subsamples an angle channel wherever two keys differ by 180 degrees or more, one
  // sample per 90 degrees: a huge step makes millions of samples, and a step too short for the
  // float times never advances.
  std::string checkAngleKeys(size_t sampler, const AccessorData& times,
                             const AccessorData& values) const {
    const auto timeAt = [&](uint64_t k) {
      return times.array->values[times.offset + k * times.stride];
    };
    const auto angleAt = [&](uint64_t k) {
      return values.array->values[values.offset + k * values.stride];
    };
    for (uint64_t k = 1; k < times.count; ++k) {
      const double gap = timeAt(k) - timeAt(k - 1);
      if (!(gap > 0.0)) return at(sampler) + ": angle key times must increase";
      const double step = std::fabs(angleAt(k) - angleAt(k - 1));
      if (step < 180.0) continue;
      if (step > 36000.0)
        return at(sampler) + ": angle keys " + std::to_string(k - 1) + " and " + std::to_string(k) +
               " differ by more than 36000 degrees";
      const double scale = std::max(1.0, std::fabs(timeAt(k)));
      if (gap * 90.0 / step < 1e-5 * scale)
        return at(sampler) + ": angle keys " + std::to_string(k - 1) + " and " + std::to_string(k) +
               " are too close in time for their angle step";
    }
    return {};
  }

  // Assimp applies an <instance_material>'s <bind_vertex_input> to the material list's first
  // entry when it names no material: there must be one (a <material> whose effect exists).
  std::string checkMaterialBindings() {
    size_t binding = kNone;
    for (size_t e = 0; e < elements_.size() && binding == kNone; ++e)
      if (elements_[e].name == "bind_vertex_input") binding = e;
    if (binding == kNone) return {};
    for (size_t m = 0; m < elements_.size(); ++m) {
      if (elements_[m].name != "material") continue;
      for (const size_t effect : children(m, "instance_effect")) {
        const std::string url = attributeOr(effect, "url");
        if (url.size() < 2 || url[0] != '#') continue;
        const auto it = ids_.find(url.substr(1));
        if (it != ids_.end() && elements_[it->second].name == "effect") return {};
      }
    }
    return at(binding) + ": a vertex input binding, but no <material> with an <effect>";
  }

  std::string_view data_;
  std::vector<Element> elements_;
  std::map<std::string, size_t> ids_;
  std::map<std::string, ArrayData> arrays_;
  std::map<std::string, AccessorData> accessors_;
  std::map<std::string, uint64_t> geometry_vertices_;  // geometry id -> POSITION count
  std::set<std::string> node_ids_, node_names_, node_sids_;
};

}  // namespace

std::string checkCollada(const char* data, size_t size) { return ColladaChecker(data, size).run(); }

bool mayBeReadAsCollada(const char* data, size_t size) {
  // Assimp's signature test (SearchFileHeaderForToken): "<collada" in the first 200 bytes,
  // lower-cased, NULs dropped.
  std::string head;
  for (size_t i = 0; i < std::min<size_t>(size, 200); ++i) {
    const unsigned char c = static_cast<unsigned char>(data[i]);
    if (c != 0) head.push_back(static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c));
  }
  if (head.find("<collada") != std::string::npos) return true;
  // Or a zip archive naming a .dae (its entry names are stored uncompressed).
  if (size < 4 || std::memcmp(data, "PK\x03\x04", 4) != 0) return false;
  for (size_t i = 0; i + 4 <= size; ++i) {
    if (data[i] == '.' && (data[i + 1] | 0x20) == 'd' && (data[i + 2] | 0x20) == 'a' &&
        (data[i + 3] | 0x20) == 'e')
      return true;
  }
  return false;
}

}  // namespace vertexpipe::io::detail
