// SPDX-License-Identifier: MIT
#include "scene.h"

#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "tube.h"
#include "vertexpipe/spheremap.h"

namespace vertexpipe::io {
namespace {

using nlohmann::json;

// Thrown inside the parser only, caught by parseScene(): the message starts with the pointer.
struct JsonError {
  std::string message;
};

[[noreturn]] void fail(const std::string& pointer, const std::string& what) {
  throw JsonError{(pointer.empty() ? std::string("/") : pointer) + ": " + what};
}

std::string child(const std::string& pointer, const std::string& key) {
  // RFC 6901 escaping, so a key containing '/' or '~' still names one member.
  std::string escaped;
  for (const char c : key) {
    if (c == '~') {
      escaped += "~0";
    } else if (c == '/') {
      escaped += "~1";
    } else {
      escaped += c;
    }
  }
  return pointer + "/" + escaped;
}

std::string child(const std::string& pointer, size_t index) {
  return pointer + "/" + std::to_string(index);
}

// Builds the document as json::parse() does, keeping track of where it is, so that a number
// beyond the double range, which nlohmann::json refuses as a "number overflow" with no place in
// the document, fails with its JSON pointer like every other bad value.
class DocumentReader {
 public:
  explicit DocumentReader(json* root) : root_(root) {}

  bool null() { return add(json(nullptr)); }
  bool boolean(bool value) { return add(json(value)); }
  bool number_integer(json::number_integer_t value) { return add(json(value)); }
  bool number_unsigned(json::number_unsigned_t value) { return add(json(value)); }
  bool number_float(json::number_float_t value, const std::string&) { return add(json(value)); }
  bool string(std::string& value) { return add(json(std::move(value))); }
  bool binary(json::binary_t& value) { return add(json::binary(std::move(value))); }
  bool start_object(std::size_t) { return open(json::object()); }
  bool key(std::string& key) {
    key_ = std::move(key);
    return true;
  }
  bool end_object() { return close(); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_array() { return close(); }
  template <class Exception>
  bool parse_error(std::size_t, const std::string& token, const Exception& error) {
    constexpr int kNumberOverflow = 406;  // nlohmann::json's out_of_range.406
    if (error.id == kNumberOverflow) fail(nextPointer(), token + " is outside the float range");
    throw error;  // the caller reports syntax errors with their line and column
  }

 private:
  struct Open {
    json* value;
    std::string pointer;
  };

  // The pointer of the value about to be read.
  std::string nextPointer() const {
    if (open_.empty()) return {};
    const Open& parent = open_.back();
    return parent.value->is_array() ? child(parent.pointer, parent.value->size())
                                    : child(parent.pointer, key_);
  }
  // Places `value` in the innermost open container (the last key of an object wins, as in
  // json::parse()); returns where it went.
  json* place(json value) {
    if (open_.empty()) {
      *root_ = std::move(value);
      return root_;
    }
    json& parent = *open_.back().value;
    if (parent.is_array()) {
      parent.push_back(std::move(value));
      return &parent.back();
    }
    json& slot = parent[key_];
    slot = std::move(value);
    return &slot;
  }
  bool add(json value) {
    place(std::move(value));
    return true;
  }
  // A container is only appended to while it is the innermost open one, so the pointers held
  // here stay valid.
  bool open(json container) {
    std::string pointer = nextPointer();
    open_.push_back({place(std::move(container)), std::move(pointer)});
    return true;
  }
  bool close() {
    open_.pop_back();
    return true;
  }

  json* root_;
  std::vector<Open> open_;
  std::string key_;
};

// The shortest text that reads back as `value` ("1e+39").
std::string shortest(double value) {
  char text[32];
  const auto [end, error] = std::to_chars(text, text + sizeof(text), value);
  return error == std::errc() ? std::string(text, end) : std::to_string(value);
}

std::string joinNames(std::initializer_list<const char*> names) {
  std::string list;
  for (const char* n : names) {
    if (!list.empty()) list += ", ";
    list += n;
  }
  return list;
}

// An object whose keys must all be among `allowed`.
void expectObject(const json& j, const std::string& pointer,
                  std::initializer_list<const char*> allowed) {
  if (!j.is_object()) fail(pointer, "expected an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* a : allowed) known = known || it.key() == a;
    if (!known)
      fail(child(pointer, it.key()), "unknown key (expected one of: " + joinNames(allowed) + ")");
  }
}

const json* member(const json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

// The smallest magnitude that rounds to infinity as a float: FLT_MAX plus half its ulp. Below
// it a double rounds to a finite float (3.4028235e38, FLT_MAX as printed, is a little above
// FLT_MAX as a double).
constexpr double kFloatOverflow = 0x1.ffffffp+127;
static_assert(kFloatOverflow > std::numeric_limits<float>::max());

// Every number of a scene ends up in a float (the matrices, the camera, the projection, the
// sphere map) or is used at float precision (the time, the angles), so one beyond the float range
// is an error here, where it can be named, not an infinity that turns every output into NaN.
double number(const json& j, const std::string& pointer) {
  if (!j.is_number()) fail(pointer, "expected a number");
  const double v = j.get<double>();
  if (!(std::fabs(v) < kFloatOverflow)) fail(pointer, shortest(v) + " is outside the float range");
  return v;
}

// A matrix computed in double from numbers inside the float range can still leave it (an eye
// far out, near and far a few ulps apart, right almost equal to left).
glm::mat4 floatMatrix(const glm::dmat4& m, const std::string& pointer, const char* what) {
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      if (!(std::fabs(m[c][r]) < kFloatOverflow))
        fail(pointer, std::string(what) + " is outside the float range (column " +
                          std::to_string(c) + ", row " + std::to_string(r) + ": " +
                          shortest(m[c][r]) + ")");
    }
  }
  return glm::mat4(m);
}

double number(const json& j, const std::string& pointer, double lo, double hi) {
  const double v = number(j, pointer);
  if (v < lo || v > hi) {
    std::ostringstream range;
    range << "expected a number in [" << lo << ", " << hi << "], got " << v;
    fail(pointer, range.str());
  }
  return v;
}

uint32_t integer(const json& j, const std::string& pointer, uint32_t lo, uint32_t hi) {
  if (!j.is_number_integer()) fail(pointer, "expected an integer");
  const long long v = j.get<long long>();
  if (v < lo || v > hi)
    fail(pointer, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "], got " + std::to_string(v));
  return static_cast<uint32_t>(v);
}

bool boolean(const json& j, const std::string& pointer) {
  if (!j.is_boolean()) fail(pointer, "expected true or false");
  return j.get<bool>();
}

const std::string& text(const json& j, const std::string& pointer) {
  if (!j.is_string()) fail(pointer, "expected a string");
  return j.get_ref<const std::string&>();
}

template <class Enum>
struct Choice {
  const char* name;
  Enum value;
};

template <class Enum, size_t N>
Enum choice(const json& j, const std::string& pointer, const Choice<Enum> (&choices)[N]) {
  const std::string& s = text(j, pointer);
  std::string names;
  for (const Choice<Enum>& c : choices) {
    if (s == c.name) return c.value;
    names += names.empty() ? "" : ", ";
    names += c.name;
  }
  fail(pointer, "unknown value '" + s + "' (expected one of: " + names + ")");
}

template <int N>
glm::vec<N, double> vector(const json& j, const std::string& pointer) {
  if (!j.is_array() || j.size() != N)
    fail(pointer, "expected an array of " + std::to_string(N) + " numbers");
  glm::vec<N, double> v;
  for (int i = 0; i < N; ++i)
    v[i] = number(j[static_cast<size_t>(i)], child(pointer, static_cast<size_t>(i)));
  return v;
}

// 16 numbers, column-major (GLM storage order; also a D3DMATRIX's order).
glm::mat4 matrix(const json& j, const std::string& pointer) {
  if (!j.is_array() || j.size() != 16) fail(pointer, "expected an array of 16 numbers");
  glm::mat4 m;
  float* values = glm::value_ptr(m);
  for (size_t i = 0; i < 16; ++i) values[i] = static_cast<float>(number(j[i], child(pointer, i)));
  return m;
}

glm::mat4 parseWorld(const json& j, const std::string& p) {
  expectObject(j, p, {"matrix", "translate", "rotate", "scale"});
  if (const json* m = member(j, "matrix")) {
    if (j.size() != 1) fail(p, "'matrix' excludes translate, rotate and scale");
    return matrix(*m, child(p, "matrix"));
  }
  glm::dmat4 world(1.0);
  if (const json* t = member(j, "translate"))
    world = glm::translate(world, vector<3>(*t, child(p, "translate")));
  if (const json* r = member(j, "rotate")) {
    const std::string rp = child(p, "rotate");
    expectObject(*r, rp, {"axis", "degrees"});
    const json* axis = member(*r, "axis");
    const json* degrees = member(*r, "degrees");
    if (axis == nullptr) fail(child(rp, "axis"), "missing");
    if (degrees == nullptr) fail(child(rp, "degrees"), "missing");
    const glm::dvec3 a = vector<3>(*axis, child(rp, "axis"));
    if (glm::length(a) == 0.0) fail(child(rp, "axis"), "the axis must not be zero");
    world =
        glm::rotate(world, glm::radians(number(*degrees, child(rp, "degrees"))), glm::normalize(a));
  }
  if (const json* s = member(j, "scale")) {
    const std::string sp = child(p, "scale");
    const glm::dvec3 scale = s->is_array() ? vector<3>(*s, sp) : glm::dvec3(number(*s, sp));
    world = glm::scale(world, scale);
  }
  return floatMatrix(world, p, "the world matrix");
}

glm::mat4 parseCamera(const json& j, const std::string& p, Handedness handedness) {
  expectObject(j, p, {"matrix", "eye", "target", "up"});
  if (const json* m = member(j, "matrix")) {
    if (j.size() != 1) fail(p, "'matrix' excludes eye, target and up");
    return matrix(*m, child(p, "matrix"));
  }
  for (const char* key : {"eye", "target"})
    if (member(j, key) == nullptr) fail(child(p, key), "missing (or give 'matrix')");
  const glm::dvec3 eye = vector<3>(j["eye"], child(p, "eye"));
  const glm::dvec3 target = vector<3>(j["target"], child(p, "target"));
  const glm::dvec3 up =
      member(j, "up") != nullptr ? vector<3>(j["up"], child(p, "up")) : glm::dvec3(0, 1, 0);
  const glm::dvec3 forward = target - eye;
  if (glm::length(forward) == 0.0) fail(p, "eye and target coincide");
  if (glm::length(glm::cross(forward, up)) <= 1e-9 * glm::length(forward) * glm::length(up))
    fail(child(p, "up"), "up is zero or parallel to the view direction");
  return floatMatrix(handedness == Handedness::kLeft ? glm::lookAtLH(eye, target, up)
                                                     : glm::lookAtRH(eye, target, up),
                     p, "the view matrix");
}

glm::mat4 parseProjection(const json& j, const std::string& p, Handedness handedness) {
  if (!j.is_object()) fail(p, "expected an object");
  if (const json* m = member(j, "matrix")) {
    expectObject(j, p, {"matrix"});
    return matrix(*m, child(p, "matrix"));
  }
  const json* type = member(j, "type");
  if (type == nullptr)
    fail(child(p, "type"), "missing (perspective or orthographic, or give 'matrix')");
  enum class Kind { kPerspective, kOrthographic };
  static const Choice<Kind> kKinds[] = {{"perspective", Kind::kPerspective},
                                        {"orthographic", Kind::kOrthographic}};
  const Kind kind = choice(*type, child(p, "type"), kKinds);
  // Direct3D's depth range is 0..1, OpenGL's -1..1: the scene's handedness picks the convention
  // unless "depth" says otherwise.
  enum class Depth { kZeroToOne, kMinusOneToOne };
  static const Choice<Depth> kDepths[] = {{"zero_to_one", Depth::kZeroToOne},
                                          {"minus_one_to_one", Depth::kMinusOneToOne}};
  const auto near_far = [&](double* n, double* f) {
    if (member(j, "near") == nullptr) fail(child(p, "near"), "missing");
    if (member(j, "far") == nullptr) fail(child(p, "far"), "missing");
    *n = number(j["near"], child(p, "near"));
    *f = number(j["far"], child(p, "far"));
    if (*n == *f) fail(child(p, "far"), "far equals near");
  };
  const auto depth = [&]() {
    if (const json* d = member(j, "depth")) return choice(*d, child(p, "depth"), kDepths);
    return handedness == Handedness::kLeft ? Depth::kZeroToOne : Depth::kMinusOneToOne;
  };
  const bool left = handedness == Handedness::kLeft;
  double n = 0, f = 0;
  if (kind == Kind::kPerspective) {
    expectObject(j, p, {"type", "fov_y_degrees", "aspect", "near", "far", "depth"});
    for (const char* key : {"fov_y_degrees", "aspect"})
      if (member(j, key) == nullptr) fail(child(p, key), "missing");
    const double fov =
        glm::radians(number(j["fov_y_degrees"], child(p, "fov_y_degrees"), 1e-3, 179.9));
    const double aspect = number(j["aspect"], child(p, "aspect"), 1e-6, 1e6);
    near_far(&n, &f);
    if (n <= 0.0) fail(child(p, "near"), "a perspective near plane must be positive");
    const bool zo = depth() == Depth::kZeroToOne;
    if (left)
      return floatMatrix(
          zo ? glm::perspectiveLH_ZO(fov, aspect, n, f) : glm::perspectiveLH_NO(fov, aspect, n, f),
          p, "the projection matrix");
    return floatMatrix(
        zo ? glm::perspectiveRH_ZO(fov, aspect, n, f) : glm::perspectiveRH_NO(fov, aspect, n, f), p,
        "the projection matrix");
  }
  expectObject(j, p, {"type", "left", "right", "bottom", "top", "near", "far", "depth"});
  double bounds[4];
  const char* names[4] = {"left", "right", "bottom", "top"};
  for (int i = 0; i < 4; ++i) {
    if (member(j, names[i]) == nullptr) fail(child(p, names[i]), "missing");
    bounds[i] = number(j[names[i]], child(p, names[i]));
  }
  if (bounds[0] == bounds[1]) fail(child(p, "right"), "right equals left");
  if (bounds[2] == bounds[3]) fail(child(p, "top"), "top equals bottom");
  near_far(&n, &f);
  const bool zo = depth() == Depth::kZeroToOne;
  if (left)
    return floatMatrix(zo ? glm::orthoLH_ZO(bounds[0], bounds[1], bounds[2], bounds[3], n, f)
                          : glm::orthoLH_NO(bounds[0], bounds[1], bounds[2], bounds[3], n, f),
                       p, "the projection matrix");
  return floatMatrix(zo ? glm::orthoRH_ZO(bounds[0], bounds[1], bounds[2], bounds[3], n, f)
                        : glm::orthoRH_NO(bounds[0], bounds[1], bounds[2], bounds[3], n, f),
                     p, "the projection matrix");
}

void parseSkinning(const json& j, const std::string& p, SceneSpec* spec) {
  expectObject(j, p, {"influences", "weights", "index_type", "normal_matrix"});
  SceneDesc& s = spec->scene;
  if (const json* v = member(j, "influences")) {
    s.influences = integer(*v, child(p, "influences"), 0, kMaxInfluences);
    spec->influences_from_mesh = false;
  }
  if (const json* v = member(j, "weights")) {
    static const Choice<WeightMode> kModes[] = {{"explicit", WeightMode::kExplicit},
                                                {"implicit_last", WeightMode::kImplicitLast}};
    s.weight_mode = choice(*v, child(p, "weights"), kModes);
  }
  if (const json* v = member(j, "index_type")) {
    static const Choice<IndexType> kTypes[] = {{"u8", IndexType::kU8}, {"u16", IndexType::kU16}};
    s.index_type = choice(*v, child(p, "index_type"), kTypes);
    spec->index_type_from_mesh = false;
  }
  if (const json* v = member(j, "normal_matrix")) {
    static const Choice<NormalMatrixMode> kModes[] = {
        {"inverse_transpose", NormalMatrixMode::kInverseTranspose},
        {"bone_matrix", NormalMatrixMode::kBoneMatrix}};
    s.normal_matrix = choice(*v, child(p, "normal_matrix"), kModes);
  }
}

void parseTexgen(const json& j, const std::string& p, SceneDesc* s) {
  expectObject(j, p, {"mode", "viewer"});
  if (const json* v = member(j, "mode")) {
    static const Choice<TexGen> kModes[] = {{"none", TexGen::kNone},
                                            {"pass_through", TexGen::kPassThrough},
                                            {"camera_normal", TexGen::kCameraSpaceNormal},
                                            {"camera_position", TexGen::kCameraSpacePosition},
                                            {"reflection", TexGen::kReflection},
                                            {"sphere_map", TexGen::kSphereMap}};
    s->texgen = choice(*v, child(p, "mode"), kModes);
  }
  if (const json* v = member(j, "viewer")) {
    static const Choice<Viewer> kViewers[] = {{"local", Viewer::kLocal},
                                              {"orthogonal", Viewer::kOrthogonal}};
    s->viewer = choice(*v, child(p, "viewer"), kViewers);
  }
}

glm::mat4 parseSphereMap(const json& j, const std::string& p, const SceneDesc& scene) {
  expectObject(j, p, {"source", "scale", "trim", "ellipse", "atlas"});
  SphereMapLayout layout;
  layout.handedness = scene.handedness;
  // Defaults follow the texgen: the exact sphere map's (s, t) needs no scale; the linear method
  // uses 1/2 for normals (exact for an infinite viewer) and 1/4 for reflections.
  layout.source =
      scene.texgen == TexGen::kSphereMap ? SphereMapSource::kExact : SphereMapSource::kLinear;
  layout.scale = scene.texgen == TexGen::kCameraSpaceNormal ? 0.5f : 0.25f;
  if (const json* v = member(j, "source")) {
    static const Choice<SphereMapSource> kSources[] = {{"linear", SphereMapSource::kLinear},
                                                       {"exact", SphereMapSource::kExact}};
    layout.source = choice(*v, child(p, "source"), kSources);
  }
  if (const json* v = member(j, "scale"))
    layout.scale = static_cast<float>(number(*v, child(p, "scale"), 1e-6, 1e6));
  if (const json* v = member(j, "trim")) {
    const std::string tp = child(p, "trim");
    if (v->is_object()) {
      expectObject(*v, tp, {"texels", "margin"});
      if (member(*v, "texels") == nullptr) fail(child(tp, "texels"), "missing");
      const uint32_t texels = integer((*v)["texels"], child(tp, "texels"), 1, 1u << 20);
      const float margin =
          member(*v, "margin") != nullptr
              ? static_cast<float>(number((*v)["margin"], child(tp, "margin"), 0, 1e6))
              : 1.0f;
      layout.trim = sphereMapTrim(texels, margin);
      if (!(layout.trim > 0.0f)) fail(tp, "the margin leaves nothing of the map");
    } else {
      layout.trim = static_cast<float>(number(*v, tp, 1e-6, 1.0));
    }
  }
  if (const json* v = member(j, "ellipse")) {
    const glm::dvec2 e = vector<2>(*v, child(p, "ellipse"));
    if (!(e.x > 0.0) || !(e.y > 0.0)) fail(child(p, "ellipse"), "both factors must be positive");
    layout.ellipse_x = static_cast<float>(e.x);
    layout.ellipse_y = static_cast<float>(e.y);
  }
  if (const json* v = member(j, "atlas")) {
    const std::string ap = child(p, "atlas");
    expectObject(*v, ap, {"columns", "rows", "column", "row"});
    for (const char* key : {"columns", "rows", "column", "row"})
      if (member(*v, key) == nullptr) fail(child(ap, key), "missing");
    layout.atlas_columns = integer((*v)["columns"], child(ap, "columns"), 1, 4096);
    layout.atlas_rows = integer((*v)["rows"], child(ap, "rows"), 1, 4096);
    layout.cell_column = integer((*v)["column"], child(ap, "column"), 0, layout.atlas_columns - 1);
    layout.cell_row = integer((*v)["row"], child(ap, "row"), 0, layout.atlas_rows - 1);
  }
  glm::mat4 m(1.0f);
  if (!sphereMapMatrix(layout, &m)) fail(p, "sphereMapMatrix rejected the layout");
  // Computed in float: a large ellipse factor times the scale can overflow.
  return floatMatrix(glm::dmat4(m), p, "the sphere-map matrix");
}

void parseTexture(const json& j, const std::string& p, SceneSpec* spec) {
  expectObject(j, p, {"matrix", "sphere_map", "count", "projected", "divide_per_vertex"});
  SceneDesc& s = spec->scene;
  if (const json* v = member(j, "count")) s.texcoord_count = integer(*v, child(p, "count"), 2, 4);
  if (const json* v = member(j, "projected")) s.projected = boolean(*v, child(p, "projected"));
  if (const json* v = member(j, "divide_per_vertex"))
    s.divide_per_vertex = boolean(*v, child(p, "divide_per_vertex"));
  if (s.divide_per_vertex && !s.projected)
    fail(child(p, "divide_per_vertex"), "needs \"projected\": true");
  const json* raw = member(j, "matrix");
  const json* sphere = member(j, "sphere_map");
  if (raw != nullptr && sphere != nullptr) fail(p, "give either 'matrix' or 'sphere_map'");
  // The sphere-map helpers read the texgen and the handedness: the caller parses those first.
  if (raw != nullptr) spec->texture = matrix(*raw, child(p, "matrix"));
  if (sphere != nullptr) spec->texture = parseSphereMap(*sphere, child(p, "sphere_map"), s);
}

void parseTangents(const json& j, const std::string& p, SceneDesc* s) {
  expectObject(j, p, {"orthogonalize", "normalize", "sign"});
  if (const json* v = member(j, "orthogonalize"))
    s->orthogonalize_tangent = boolean(*v, child(p, "orthogonalize"));
  if (const json* v = member(j, "normalize"))
    s->normalize_tangent = boolean(*v, child(p, "normalize"));
  if (const json* v = member(j, "sign")) {
    static const Choice<TangentSign> kSigns[] = {{"flip", TangentSign::kFlipWhenMirrored},
                                                 {"copy", TangentSign::kCopy}};
    s->tangent_sign = choice(*v, child(p, "sign"), kSigns);
  }
}

void parseMorph(const json& j, const std::string& p, SceneSpec* spec) {
  expectObject(j, p, {"renormalize", "weights"});
  if (const json* v = member(j, "renormalize"))
    spec->morph_renormalize = boolean(*v, child(p, "renormalize"));
  if (const json* v = member(j, "weights")) {
    const std::string wp = child(p, "weights");
    if (!v->is_array() || v->size() > kMaxMorphTargets)
      fail(wp, "expected an array of at most " + std::to_string(kMaxMorphTargets) + " numbers");
    spec->morph_weights_given = true;
    for (size_t i = 0; i < v->size(); ++i)
      spec->morph_weights.push_back(static_cast<float>(number((*v)[i], child(wp, i))));
  }
}

uint32_t parseOutputs(const json& j, const std::string& p) {
  if (!j.is_array() || j.empty()) fail(p, "expected a non-empty array of output names");
  static const Choice<uint32_t> kOutputs[] = {
      {"position", kOutputPosition}, {"clip", kOutputClip},       {"normal", kOutputNormal},
      {"texcoord", kOutputTexcoord}, {"tangent", kOutputTangent}, {"bitangent", kOutputBitangent}};
  uint32_t outputs = 0;
  for (size_t i = 0; i < j.size(); ++i) {
    const uint32_t bit = choice(j[i], child(p, i), kOutputs);
    if ((outputs & bit) != 0) fail(child(p, i), "listed twice");
    outputs |= bit;
  }
  return outputs;
}

void parseDocument(const json& root, const std::string& name, SceneSpec* spec) {
  expectObject(root, "",
               {"mesh", "time", "animation", "handedness", "world", "camera", "projection",
                "skinning", "normals", "normalize", "texgen", "texture", "tangents", "morph",
                "outputs", "precision", "isa"});
  SceneDesc& s = spec->scene;
  const json* mesh = member(root, "mesh");
  if (mesh == nullptr) fail("/mesh", "missing (a path relative to the scene, or builtin:NAME)");
  spec->mesh = text(*mesh, "/mesh");
  if (spec->mesh.empty()) fail("/mesh", "empty");
  if (spec->mesh.rfind("builtin:", 0) == 0) {
    const std::string builtin = spec->mesh.substr(8);
    if (builtin != "torus" && builtin != "sphere" && builtin != "tube")
      fail("/mesh", "unknown builtin '" + builtin + "' (expected torus, sphere or tube)");
    spec->mesh_path = spec->mesh;
  } else {
    const std::filesystem::path mesh_path(spec->mesh);
    spec->mesh_path = mesh_path.is_absolute()
                          ? spec->mesh
                          : (std::filesystem::path(name).parent_path() / mesh_path).string();
  }
  if (const json* v = member(root, "time")) spec->time_seconds = number(*v, "/time");
  if (const json* v = member(root, "animation"))
    spec->animation = integer(*v, "/animation", 0, 1u << 20);
  if (const json* v = member(root, "handedness")) {
    static const Choice<Handedness> kHands[] = {{"left", Handedness::kLeft},
                                                {"right", Handedness::kRight}};
    s.handedness = choice(*v, "/handedness", kHands);
  }
  if (const json* v = member(root, "world")) spec->world = parseWorld(*v, "/world");
  if (const json* v = member(root, "camera")) spec->view = parseCamera(*v, "/camera", s.handedness);
  if (const json* v = member(root, "projection"))
    spec->projection = parseProjection(*v, "/projection", s.handedness);
  if (const json* v = member(root, "skinning")) parseSkinning(*v, "/skinning", spec);
  if (const json* v = member(root, "normals")) {
    static const Choice<Normals> kSources[] = {{"file", Normals::kFile},
                                               {"recompute", Normals::kRecompute}};
    spec->normals = choice(*v, "/normals", kSources);
  }
  if (const json* v = member(root, "normalize")) s.normalize = boolean(*v, "/normalize");
  if (const json* v = member(root, "texgen")) parseTexgen(*v, "/texgen", &s);
  if (const json* v = member(root, "texture")) parseTexture(*v, "/texture", spec);
  if (const json* v = member(root, "tangents")) parseTangents(*v, "/tangents", &s);
  if (const json* v = member(root, "morph")) parseMorph(*v, "/morph", spec);
  if (const json* v = member(root, "outputs")) s.outputs = parseOutputs(*v, "/outputs");
  if (s.orthogonalize_tangent && (s.outputs & (kOutputTangent | kOutputBitangent)) == 0)
    fail("/tangents/orthogonalize", "needs a 'tangent' or 'bitangent' output");
  if ((s.outputs & kOutputTexcoord) != 0 && s.texgen == TexGen::kNone)
    fail("/outputs", "'texcoord' needs a texgen mode other than none");
  if (const json* v = member(root, "precision")) {
    if (!parsePrecision(text(*v, "/precision").c_str(), &s.precision))
      fail("/precision", "unknown precision '" + v->get<std::string>() +
                             "' (expected fast, refined, exact or deterministic)");
  }
  if (const json* v = member(root, "isa")) {
    if (!parseIsa(text(*v, "/isa").c_str(), &spec->options.isa))
      fail("/isa", "unknown ISA '" + v->get<std::string>() +
                       "' (expected auto, scalar, sse4.1, avx2 or avx512)");
  }
}

// The generated torus and sphere come with their exact normals and texture coordinates. Asked
// to recompute the normals, the mesh goes through an in-memory .om file and the loader, so they
// are computed exactly as for a file.
Result builtinMesh(meshdata::MeshData mesh, const std::string& name, const LoadOptions& options,
                   LoadedMesh* out) {
  if (options.normals == Normals::kRecompute) {
    std::vector<char> blob;
    if (Result r = staticMeshBlob(mesh, "om", &blob); !r) return r;
    if (Result r = loadMeshFromMemory(blob.data(), blob.size(), name + ".om", options, out); !r)
      return r;
    out->mesh.name = mesh.name;
  } else {
    out->mesh = std::move(mesh);
    out->normals_from_file = true;
    out->texcoords_from_file = true;
  }
  out->loader = "builtin";
  return Result::success();
}

Result loadSceneMesh(const SceneSpec& spec, const std::string& name, LoadedMesh* out) {
  LoadOptions options;
  options.time_seconds = spec.time_seconds;
  options.animation = spec.animation;
  options.normals = spec.normals;
  if (spec.mesh_path == "builtin:torus")
    return builtinMesh(meshdata::makeTorus(), spec.mesh_path, options, out);
  if (spec.mesh_path == "builtin:sphere")
    return builtinMesh(meshdata::makeSphere(), spec.mesh_path, options, out);
  if (spec.mesh_path == "builtin:tube") {
    if (Result r = tubeMesh(TubeOptions{}, options, out); !r)
      return Result::failure(name + ": " + r.error);
    out->mesh.name = spec.mesh_path;
    return Result::success();
  }
  return loadMesh(spec.mesh_path, options, out);
}

// The morph stage of the mesh's targets: position deltas where a target has them and the scene
// uses positions, normal deltas where a target has them and the scene computes normals, tangent
// deltas where a target has them and the scene writes tangents (the library refuses deltas a
// scene would not use; requiredStreams() is empty for a scene it refuses). Targets that move
// none of them leave the stage out, as do meshes without targets.
Result completeMorph(const SceneSpec& spec, const std::string& name, const meshdata::MeshData& mesh,
                     SceneDesc* scene) {
  enum Set { kPositions, kNormals, kTangents };
  bool has[3] = {};
  for (const meshdata::MeshData::MorphTarget& t : mesh.morph_targets) {
    has[kPositions] = has[kPositions] || !t.position[0].empty();
    has[kNormals] = has[kNormals] || !t.normal[0].empty();
    has[kTangents] = has[kTangents] || !t.tangent[0].empty();
  }
  const auto used = [&](Set set) {
    SceneDesc probe = *scene;
    probe.morph.targets = static_cast<uint32_t>(mesh.morph_targets.size());
    probe.morph.positions = set == kPositions;
    probe.morph.normals = set == kNormals;
    probe.morph.tangents = set == kTangents;
    const StreamSet::Inputs in = requiredStreams(probe).in;
    return set == kPositions ? in.morph_position[0]
           : set == kNormals ? in.morph_normal[0]
                             : in.morph_tangent[0];
  };
  MorphDesc& morph = scene->morph;
  morph = MorphDesc{};
  if (!mesh.morph_targets.empty()) {
    const bool positions = has[kPositions] && used(kPositions);
    const bool normals = has[kNormals] && used(kNormals);
    const bool tangents = has[kTangents] && used(kTangents);
    if (positions || normals || tangents) {
      morph.targets = static_cast<uint32_t>(mesh.morph_targets.size());
      morph.positions = positions;
      morph.normals = normals;
      morph.tangents = tangents;
    } else {
      morph.positions = false;
    }
  }
  if (spec.morph_renormalize && !morph.normals && !morph.tangents)
    return Result::failure(
        name + ": /morph/renormalize: renormalizes morphed normals and tangents, " + "and " +
        (mesh.morph_targets.empty() ? spec.mesh_path + " has no morph targets"
                                    : std::string("no morph target of ") + spec.mesh_path +
                                          " moves a normal or tangent the scene computes"));
  morph.renormalize = spec.morph_renormalize;
  return Result::success();
}

// A target without the deltas the scene streams moves nothing there: zeros, so every target
// has the same streams (MorphTarget).
void fillMissingDeltas(const MorphDesc& morph, meshdata::MeshData* mesh) {
  const size_t n = mesh->vertexCount();
  for (meshdata::MeshData::MorphTarget& t : mesh->morph_targets) {
    for (int c = 0; c < 3; ++c) {
      if (morph.positions && t.position[c].empty()) t.position[c].assign(n, 0.0f);
      if (morph.normals && t.normal[c].empty()) t.normal[c].assign(n, 0.0f);
      if (morph.tangents && t.tangent[c].empty()) t.tangent[c].assign(n, 0.0f);
    }
  }
}

// The scene's `count` influences of a mesh that has more: the `count` largest (the loaders sort
// them), renormalised to sum 1 as the loaders do for the 8 largest.
void keepLargest(uint32_t count, meshdata::MeshData* mesh) {
  for (size_t i = 0; i < mesh->vertexCount(); ++i) {
    double sum = 0.0;
    for (uint32_t j = 0; j < count; ++j) sum += mesh->weight[j][i];
    if (!(sum > 0.0)) continue;
    for (uint32_t j = 0; j < count; ++j)
      mesh->weight[j][i] = static_cast<float>(mesh->weight[j][i] / sum);
  }
}

}  // namespace

Result parseScene(const std::string& document, const std::string& name, SceneSpec* out) {
  SceneSpec spec;
  try {
    json root;
    DocumentReader reader(&root);
    json::sax_parse(document, &reader);
    parseDocument(root, name, &spec);
  } catch (const JsonError& e) {
    return Result::failure(name + ": " + e.message);
  } catch (const json::parse_error& e) {
    // what() is "[json.exception.parse_error.101] parse error at line 3, column 7: ..."
    std::string what = e.what();
    const size_t tag = what.find("] ");
    if (tag != std::string::npos) what = what.substr(tag + 2);
    return Result::failure(name + ": invalid JSON: " + what);
  } catch (const std::exception& e) {
    return Result::failure(name + ": " + e.what());
  }
  *out = std::move(spec);
  return Result::success();
}

Result buildScene(const SceneSpec& spec, const std::string& name, LoadedScene* out) {
  LoadedMesh loaded;
  if (Result r = loadSceneMesh(spec, name, &loaded); !r) return r;
  const meshdata::MeshData& mesh = loaded.mesh;
  SceneDesc scene = spec.scene;
  // The loaders give a vertex without texture coordinates zeros, which pass-through would output
  // as if they were the mesh's.
  if (scene.texgen == TexGen::kPassThrough && !loaded.texcoords_from_file) {
    const size_t n = mesh.vertexCount();
    return Result::failure(name + ": /texgen/mode: pass_through outputs the mesh's texture " +
                           "coordinates, and " + spec.mesh_path +
                           (loaded.missing_texcoords >= n
                                ? std::string(" has none")
                                : " gives " + std::to_string(loaded.missing_texcoords) +
                                      " of its " + std::to_string(n) + " vertices none"));
  }
  const bool tangents_asked = (scene.outputs & (kOutputTangent | kOutputBitangent)) != 0;
  if (tangents_asked && mesh.tangent[0].empty())
    return Result::failure(name + ": /outputs: '" +
                           ((scene.outputs & kOutputTangent) != 0 ? "tangent" : "bitangent") +
                           "' needs the mesh's tangents, and " + spec.mesh_path + " has none");
  if (mesh.morph_targets.size() > kMaxMorphTargets)
    return Result::failure(
        name + ": " + spec.mesh_path + " has " + std::to_string(mesh.morph_targets.size()) +
        " morph targets, more than the library's " + std::to_string(kMaxMorphTargets));
  if (spec.morph_weights_given && spec.morph_weights.size() != mesh.morph_targets.size())
    return Result::failure(name + ": /morph/weights: " + std::to_string(spec.morph_weights.size()) +
                           " weights, " + spec.mesh_path + " has " +
                           std::to_string(mesh.morph_targets.size()) + " morph targets");
  if (spec.influences_from_mesh) {
    scene.influences = mesh.influences;
  } else if (scene.influences > mesh.influences) {
    return Result::failure(name + ": /skinning/influences: the scene asks for " +
                           std::to_string(scene.influences) + " influences, " + spec.mesh +
                           " has " + std::to_string(mesh.influences));
  }
  scene.bone_count = scene.influences > 0 ? mesh.bone_count : 0;
  if (spec.index_type_from_mesh) {
    scene.index_type = scene.bone_count <= 256 ? IndexType::kU8 : IndexType::kU16;
  } else if (scene.index_type == IndexType::kU8 && scene.bone_count > 256) {
    return Result::failure(name + ": /skinning/index_type: u8 indices cannot address " +
                           std::to_string(scene.bone_count) + " bones");
  }
  if (scene.influences < 2 && scene.weight_mode == WeightMode::kImplicitLast &&
      scene.influences != 0)
    scene.weight_mode = WeightMode::kExplicit;  // one implicit weight is 1: the same thing
  if (Result r = completeMorph(spec, name, mesh, &scene); !r) return r;

  LoadedScene result;
  result.source = name;
  result.spec = spec;
  result.loader = loaded.loader;
  result.skinning = std::move(loaded.skinning);
  result.options = spec.options;
  meshdata::Workload& w = result.workload;
  w.name = name;
  w.mesh = std::move(loaded.mesh);
  w.scene = scene;
  w.view = spec.view;
  w.projection = spec.projection;
  w.texture = spec.texture;
  if (scene.influences > 0 && scene.influences < w.mesh.influences)
    keepLargest(scene.influences, &w.mesh);
  if (scene.morph.targets > 0) {
    w.morph_weights = spec.morph_weights_given ? spec.morph_weights : w.mesh.morph_weights;
    fillMissingDeltas(scene.morph, &w.mesh);
  }
  // Skinned: the world matrix places the skeleton's root space, so it goes into every bone.
  if (scene.influences > 0) {
    for (glm::mat4& bone : w.mesh.palette) bone = spec.world * bone;
  } else {
    w.world = spec.world;
  }
  *out = std::move(result);
  return Result::success();
}

Result loadScene(const std::string& path, LoadedScene* out) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Result::failure(path + ": cannot open the scene file");
  const std::string document((std::istreambuf_iterator<char>(file)),
                             std::istreambuf_iterator<char>());
  SceneSpec spec;
  if (Result r = parseScene(document, path, &spec); !r) return r;
  return buildScene(spec, path, out);
}

}  // namespace vertexpipe::io
