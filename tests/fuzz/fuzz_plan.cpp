// SPDX-License-Identifier: MIT
// Fuzz target: plan validation and the run it guards.
//
// The input picks a SceneDesc (mostly valid values, sometimes raw out-of-range ones), plan
// options, a frame (palette size, null palette, singular or raw matrices), a vertex count (small,
// or huge enough to overflow byte sizes) and, for every one of the 31 streams, what the caller
// passes: what the scene needs, a fresh region of a perturbed size, any region of one shared
// arena (so streams alias), a strided region (any stride, valid or not), a field of an
// interleaved vertex shared with the next streams, a null pointer with a size, or a pointer
// with size 0; and cached or write-once outputs. Then create, setFrame, scanSkinning, bind and
// one of several ways to run. The bytes left over fill the arena.
//
// What it checks, beyond "no crash, no sanitizer report":
//   - bind() reads no stream data; scanSkinning() reads only [0, vertex_count) of the inputs;
//     run() writes only elements [first, first + count) of the outputs and reads only those
//     of packed inputs (of a strided input, from element `first` to the stream's last byte).
//     Everything else of the arena is ASan-poisoned during each call, so a stray access is reported
//     where it happens (ASan granules are 8 bytes: accesses near a stream's ends may go unseen; the
//     snapshot comparison below catches such writes in every build).
//   - A call that fails writes nothing: the arena is byte-identical afterwards. A run that
//     succeeds changes only the bytes of its output range.
//   - What bind() accepts is safe independently of how the plan decided it: every stream given
//     is empty or holds vertex_count elements, positions are present, and no byte of an
//     output element belongs to another output's or an input's element.
//   - run() fails before a successful setFrame(), on a range past the vertex count, and on
//     another plan's binding.
//   - Consistency of the kernels: a run split in two ranges, runParallel() with any job
//     count, and a run with a separately prepared Pose give the bytes of one whole run; a
//     deterministic-precision plan gives the same values on the scalar kernel as on the ISA chosen
//     (NaN matches any NaN).
//   - Bounds (SceneDesc::bounds): a run takes a Bounds exactly when the scene asks for one, and
//     the box it returns is the componentwise min and max (NaN ignored) of the positions it
//     wrote, or, without a position output, of those a second plan with one computes; split
//     runs and runParallel() merge to the whole run's box.
#include <sanitizer/asan_interface.h>  // ASAN_(UN)POISON_MEMORY_REGION: no-ops without ASan

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include <glm/mat4x4.hpp>

#include "fuzz_input.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::fuzz {
namespace {

constexpr size_t kArenaBytes = size_t{64} << 10;
constexpr size_t kMaxSmallVertexCount = 300;  // > 3 x 16 lanes + 1: every tail length
constexpr size_t kMaxFrameBones = 65537;      // one past the largest valid palette

// One byte per arena byte: 1 where a call may touch it.
using ByteMask = std::vector<uint8_t>;

// One stream as the caller passed it, in arena coordinates.
struct Slot {
  const char* name;
  const void* data;
  size_t size;  // elements
  size_t element_size;
  size_t step;  // bytes from one element to the next
  bool output;
};

class Arena {
 public:
  Arena() : bytes_(new uint8_t[kArenaBytes]) {}
  ~Arena() { ASAN_UNPOISON_MEMORY_REGION(bytes_.get(), kArenaBytes); }
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  uint8_t* data() { return bytes_.get(); }
  size_t offsetOf(const void* p) const {
    return static_cast<size_t>(static_cast<const uint8_t*>(p) - bytes_.get());
  }

  // The bytes the next call may touch; the rest is poisoned. ASan tracks 8-byte granules and
  // cannot mark a granule's tail alone, so allowed granules are widened outwards.
  void allow(const ByteMask& allowed_bytes) {
    ASAN_POISON_MEMORY_REGION(bytes_.get(), kArenaBytes);
    constexpr size_t kGranule = 8;
    for (size_t g = 0; g < kArenaBytes; g += kGranule) {
      if (std::memchr(allowed_bytes.data() + g, 1, kGranule) != nullptr) {
        ASAN_UNPOISON_MEMORY_REGION(bytes_.get() + g, kGranule);
      }
    }
  }
  void allowAll() { ASAN_UNPOISON_MEMORY_REGION(bytes_.get(), kArenaBytes); }

  std::vector<uint8_t> snapshot() const {
    return std::vector<uint8_t>(bytes_.get(), bytes_.get() + kArenaBytes);
  }

 private:
  std::unique_ptr<uint8_t[]> bytes_;
};

template <class T>
void addSlot(std::vector<Slot>* slots, const char* name, const Stream<T>& s, bool output) {
  slots->push_back({name, s.data, s.size, sizeof(T), s.stride == 0 ? sizeof(T) : s.stride, output});
}

std::vector<Slot> slotsOf(const InputStreams& in, const OutputStreams& out) {
  static const char* const kIn[] = {"in.position",  "in.normal", "in.texcoord", "in.index_u8",
                                    "in.index_u16", "in.weight", "in.tangent"};
  static const char* const kOut[] = {"out.position", "out.clip",    "out.normal",
                                     "out.texcoord", "out.tangent", "out.bitangent"};
  std::vector<Slot> slots;
  for (const auto& s : in.position) addSlot(&slots, kIn[0], s, false);
  for (const auto& s : in.normal) addSlot(&slots, kIn[1], s, false);
  for (const auto& s : in.texcoord) addSlot(&slots, kIn[2], s, false);
  for (const auto& s : in.bone_index_u8) addSlot(&slots, kIn[3], s, false);
  for (const auto& s : in.bone_index_u16) addSlot(&slots, kIn[4], s, false);
  for (const auto& s : in.weight) addSlot(&slots, kIn[5], s, false);
  for (const auto& s : out.position) addSlot(&slots, kOut[0], s, true);
  for (const auto& s : out.clip) addSlot(&slots, kOut[1], s, true);
  for (const auto& s : out.normal) addSlot(&slots, kOut[2], s, true);
  for (const auto& s : out.texcoord) addSlot(&slots, kOut[3], s, true);
  for (const auto& s : in.tangent) addSlot(&slots, kIn[6], s, false);
  for (const auto& s : out.tangent) addSlot(&slots, kOut[4], s, true);
  for (const auto& s : out.bitangent) addSlot(&slots, kOut[5], s, true);
  return slots;
}

// Marks elements [first, first + count) of the selected slots, as far as each slot reaches; of
// a strided input, every byte from element `first` to its last byte (the format stages may
// load the bytes between elements).
ByteMask rangeBytes(const Arena& arena, const std::vector<Slot>& slots, size_t first, size_t count,
                    bool inputs, bool outputs) {
  ByteMask bytes(kArenaBytes, 0);
  for (const Slot& s : slots) {
    if (s.data == nullptr || first >= s.size || (s.output ? !outputs : !inputs)) continue;
    const size_t begin = arena.offsetOf(s.data) + first * s.step;
    const size_t elements = std::min(count, s.size - first);
    if (elements == 0) continue;
    if (!s.output && s.step != s.element_size) {
      const size_t end = arena.offsetOf(s.data) + (s.size - 1) * s.step + s.element_size;
      std::memset(bytes.data() + begin, 1, std::min(end, kArenaBytes) - begin);
      continue;
    }
    for (size_t i = 0; i < elements; ++i) {
      std::memset(bytes.data() + begin + i * s.step, 1, s.element_size);
    }
  }
  return bytes;
}

void checkStatus(const Status& s) {
  VERTEXPIPE_FUZZ_CHECK(s.field != nullptr && s.message != nullptr, "status strings are set");
  VERTEXPIPE_FUZZ_CHECK(std::strlen(s.message) > 0, "status has a message");
  VERTEXPIPE_FUZZ_CHECK(s.ok() == (s.code == ErrorCode::kOk), "ok() agrees with the code");
  VERTEXPIPE_FUZZ_CHECK(errorCodeName(s.code) != nullptr, "every code has a name");
}

// Mostly a valid value of [0, n), sometimes a raw byte, so validation sees out-of-range enums.
uint8_t takeChoice(FuzzInput& input, uint8_t n) {
  const uint8_t b = input.byte();
  return b < 240 ? static_cast<uint8_t>(b % n) : b;
}

SceneDesc takeScene(FuzzInput& input) {
  SceneDesc scene;
  scene.influences = takeChoice(input, kMaxInfluences + 1);
  scene.weight_mode = static_cast<WeightMode>(takeChoice(input, 2));
  scene.index_type = static_cast<IndexType>(takeChoice(input, 2));
  const uint8_t bones = input.byte();
  if (bones < 200) {
    scene.bone_count = scene.influences == 0 ? 0u : bones % 64u + 1u;
  } else if (bones < 250) {
    scene.bone_count = uint32_t{input.take<uint16_t>()} + 1u;  // 1..65536
  } else {
    scene.bone_count = input.take<uint32_t>();
  }
  scene.normal_matrix = static_cast<NormalMatrixMode>(takeChoice(input, 2));
  scene.normalize = input.flag();
  scene.texgen = static_cast<TexGen>(takeChoice(input, 6));
  scene.viewer = static_cast<Viewer>(takeChoice(input, 2));
  scene.handedness = static_cast<Handedness>(takeChoice(input, 2));
  const uint8_t count = input.byte();
  scene.texcoord_count = count < 240 ? 2u + count % 3u : count;
  scene.projected = input.flag();
  scene.divide_per_vertex = input.flag();
  const uint8_t outputs = input.byte();
  scene.outputs = outputs < 240 ? (outputs % 63u) + 1u : outputs;
  scene.precision = static_cast<Precision>(takeChoice(input, 4));
  scene.bounds = static_cast<BoundsSpace>(takeChoice(input, 2));
  // Morph targets: usually none (one zero byte), else 1..4 targets or a raw count, then one
  // byte of form and attributes (raw above 239, so validation sees unknown forms).
  const uint8_t morph = input.byte();
  scene.morph.targets = morph < 240 ? morph % 5u : morph;
  if (scene.morph.targets > 0) {
    const uint8_t flags = input.byte();
    scene.morph.form =
        flags < 240 ? static_cast<MorphForm>(flags & 1) : static_cast<MorphForm>(flags);
    scene.morph.positions = (flags & 2) == 0;
    scene.morph.normals = (flags & 4) != 0;
    scene.morph.renormalize = (flags & 8) != 0;
    scene.morph.tangents = (flags & 16) != 0;
  }
  scene.orthogonalize_tangent = input.flag();
  scene.normalize_tangent = input.flag();
  scene.tangent_sign = static_cast<TangentSign>(takeChoice(input, 2));
  return scene;
}

glm::mat4 takeMatrix(FuzzInput& input) {
  glm::mat4 m(1.0f);
  switch (input.byte() % 4) {
    case 0:  // identity
      break;
    case 1:  // a nice affine matrix: scale and translation in [-2, 2)
      for (int i = 0; i < 3; ++i) m[i][i] = (input.byte() - 128) / 64.0f;
      for (int i = 0; i < 3; ++i) m[3][i] = (input.byte() - 128) / 64.0f;
      break;
    case 2:  // raw: NaN, Inf, denormals, huge
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) m[c][r] = input.take<float>();
      }
      break;
    default:  // singular: one axis scaled to zero
      m[input.byte() % 3] = glm::vec4(0.0f);
      break;
  }
  return m;
}

// What a caller that follows the header passes for this scene (requiredStreams(); used only
// to make valid bindings likely, the checks never rely on it). An invalid scene needs nothing,
// so its streams are all the placer's other modes.
// Places streams in the arena as the input says.
class StreamPlacer {
 public:
  StreamPlacer(FuzzInput& input, Arena& arena, size_t vertex_count)
      : input_(input), arena_(arena), vertex_count_(vertex_count) {}

  // `size` elements in the next unused region (shortened to what is left).
  template <class T>
  Stream<T> region(size_t size) {
    return fresh<T>(0, size);
  }
  // Starts placing at byte `cursor`, past the regions another placer used.
  void skip(size_t cursor) { cursor_ = std::max(cursor_, cursor); }
  size_t cursor() const { return cursor_; }

  template <class T>
  void place(Stream<T>* s, bool needed) {
    const uint8_t mode = input_.byte();
    const size_t misalign = mode >> 3;  // elements past a 64-byte boundary
    switch (mode % 8) {
      case 3:  // the next field of an interleaved vertex
        *s = needed ? interleaved<T>() : Stream<T>{};
        break;
      case 4: {  // strided, by a multiple of the element size or (rarely) not
        if (!needed) {
          *s = Stream<T>{};
          break;
        }
        const size_t stride = sizeof(T) * (1 + misalign % 6) + (misalign >= 28 ? 1 : 0);
        *s = stridedRegion<T>(stride, vertex_count_);
        break;
      }
      case 5:  // present whether needed or not, size off by -2..+2
        *s = fresh<T>(misalign, perturb(vertex_count_));
        break;
      case 6: {  // anywhere: overlaps other streams
        const size_t elements = kArenaBytes / sizeof(T);
        const size_t offset = input_.take<uint16_t>() % elements;
        const size_t size = input_.take<uint16_t>() % (elements - offset + 1);
        *s = {reinterpret_cast<T*>(arena_.data() + offset * sizeof(T)), size};
        break;
      }
      case 7:  // null with a size, or a pointer with size 0
        if (misalign % 2 == 0) {
          *s = {nullptr, misalign / 2 + 1};
        } else {
          *s = {reinterpret_cast<T*>(arena_.data()), 0};
        }
        break;
      default:  // what the scene needs
        *s = needed ? fresh<T>(misalign, vertex_count_) : Stream<T>{};
        break;
    }
  }

 private:
  size_t perturb(size_t n) {
    const int delta = static_cast<int>(input_.byte() % 5) - 2;
    return delta < 0 && n < size_t(-delta) ? 0 : n + static_cast<size_t>(delta);
  }

  // `size` elements `stride` bytes apart in the next unused region, shortened to what fits.
  template <class T>
  Stream<T> stridedRegion(size_t stride, size_t size) {
    const size_t begin = std::min((cursor_ + 63) / 64 * 64, kArenaBytes);
    const size_t room = kArenaBytes - begin;
    size = room < sizeof(T) ? 0 : std::min(size, (room - sizeof(T)) / stride + 1);
    cursor_ = begin + (size == 0 ? 0 : (size - 1) * stride + sizeof(T));
    return {reinterpret_cast<T*>(arena_.data() + begin), size, stride};
  }

  // The next field of the open interleaved vertex, or the first of a new one (16 to 64 bytes).
  template <class T>
  Stream<T> interleaved() {
    record_used_ = (record_used_ + sizeof(T) - 1) / sizeof(T) * sizeof(T);
    if (record_stride_ == 0 || record_used_ + sizeof(T) > record_stride_) {
      record_stride_ = 4 * (4 + input_.byte() % 13);
      record_begin_ = std::min((cursor_ + 63) / 64 * 64, kArenaBytes);
      record_used_ = 0;
      const size_t room = kArenaBytes - record_begin_;
      record_size_ = std::min(vertex_count_, room / record_stride_);
      cursor_ = record_begin_ + record_size_ * record_stride_;
    }
    const size_t at = record_begin_ + record_used_;
    record_used_ += sizeof(T);
    return {reinterpret_cast<T*>(arena_.data() + at), record_size_, record_stride_};
  }

  // The next unused region; shortened to what is left when the arena is full.
  template <class T>
  Stream<T> fresh(size_t misalign, size_t size) {
    size_t begin = (cursor_ + 63) / 64 * 64 + misalign * sizeof(T);
    begin = std::min(begin, kArenaBytes) / sizeof(T) * sizeof(T);
    const size_t fits = (kArenaBytes - begin) / sizeof(T);
    size = std::min(size, fits);
    cursor_ = begin + size * sizeof(T);
    return {reinterpret_cast<T*>(arena_.data() + begin), size};
  }

  FuzzInput& input_;
  Arena& arena_;
  size_t vertex_count_;
  size_t cursor_ = 0;
  size_t record_begin_ = 0, record_stride_ = 0, record_used_ = 0, record_size_ = 0;
};

// Returns the arena bytes used so far (where the morph targets' streams begin).
size_t placeStreams(FuzzInput& input, Arena& arena, const SceneDesc& scene, size_t vertex_count,
                    InputStreams* in, OutputStreams* out) {
  const StreamSet need = requiredStreams(scene);
  StreamPlacer placer(input, arena, vertex_count);
  auto place = [&](auto* streams, const bool* needed, int n) {
    for (int c = 0; c < n; ++c) placer.place(&streams[c], needed[c]);
  };
  place(in->position, need.in.position, 3);
  place(in->normal, need.in.normal, 3);
  place(in->texcoord, need.in.texcoord, 2);
  place(in->bone_index_u8, need.in.bone_index_u8, kMaxInfluences);
  place(in->bone_index_u16, need.in.bone_index_u16, kMaxInfluences);
  place(in->weight, need.in.weight, kMaxInfluences);
  place(out->position, need.out.position, 3);
  place(out->clip, need.out.clip, 4);
  place(out->normal, need.out.normal, 3);
  place(out->texcoord, need.out.texcoord, 4);
  // The tangent streams after the others, so that the seeds written before them keep their
  // meaning.
  place(in->tangent, need.in.tangent, 4);
  place(out->tangent, need.out.tangent, 4);
  place(out->bitangent, need.out.bitangent, 3);
  out->memory = input.flag() ? OutputStreams::Memory::kWriteOnce : OutputStreams::Memory::kCached;
  return placer.cursor();
}

// The arena's content: the input's last bytes as they are, or as small floats in [-2, 2).
void fillArena(FuzzInput& input, Arena& arena) {
  const bool raw = input.flag();
  const uint8_t* rest = input.rest();
  const size_t n = input.remaining();
  uint8_t* bytes = arena.data();
  if (n == 0) {
    std::fill_n(bytes, kArenaBytes, uint8_t{0x3f});  // 0.747 as floats, index 63
  } else if (raw) {
    for (size_t i = 0; i < kArenaBytes; ++i) bytes[i] = rest[i % n];
  } else {
    for (size_t i = 0; i < kArenaBytes / sizeof(float); ++i) {
      const float value = (rest[i % n] - 128) / 64.0f;
      std::memcpy(bytes + i * sizeof(float), &value, sizeof(float));
    }
  }
}

// What bind() accepted must be safe to run, whatever the plan's reasoning.
void checkAcceptedBinding(const Arena& arena, const std::vector<Slot>& slots, size_t vertex_count) {
  for (const Slot& s : slots) {
    VERTEXPIPE_FUZZ_CHECK(s.data != nullptr ? s.size >= vertex_count : s.size == 0,
                          "accepted streams are empty or long enough");
  }
  VERTEXPIPE_FUZZ_CHECK(vertex_count == 0 || (slots[0].data && slots[1].data && slots[2].data),
                        "accepted bindings have positions");
  if (vertex_count == 0) return;
  // Every byte of an output element belongs to that element alone.
  std::vector<uint8_t> owners(kArenaBytes, 0);
  auto claim = [&](const Slot& s, bool exclusive) {
    const size_t begin = arena.offsetOf(s.data);
    for (size_t i = 0; i < vertex_count; ++i) {
      for (size_t b = 0; b < s.element_size; ++b) {
        uint8_t& owner = owners[begin + i * s.step + b];
        VERTEXPIPE_FUZZ_CHECK(owner != 2 && (!exclusive || owner == 0),
                              "accepted outputs overlap nothing");
        if (exclusive)
          owner = 2;
        else
          owner = owner == 0 ? 1 : owner;
      }
    }
  };
  for (const Slot& s : slots) {
    if (s.output && s.data != nullptr) claim(s, true);
  }
  for (const Slot& s : slots) {
    if (!s.output && s.data != nullptr) claim(s, false);
  }
}

std::vector<uint8_t> outputBytes(const Arena& arena, const ByteMask& mask) {
  const std::vector<uint8_t> all = arena.snapshot();
  std::vector<uint8_t> bytes;
  for (size_t i = 0; i < kArenaBytes; ++i) {
    if (mask[i]) bytes.push_back(all[i]);
  }
  return bytes;
}

// Float-wise equality where any NaN equals any NaN (payloads are not part of the contract).
bool sameValues(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i + sizeof(float) <= a.size(); i += sizeof(float)) {
    float x, y;
    std::memcpy(&x, &a[i], sizeof(float));
    std::memcpy(&y, &b[i], sizeof(float));
    if (!(std::isnan(x) && std::isnan(y)) && std::memcmp(&x, &y, sizeof(float)) != 0) {
      return false;
    }
  }
  return true;
}

// Runs job i for every i, serially, last to first: an engine's job system may use any order.
void serialSubmitter(void*, size_t job_count, void (*job)(void*, size_t), void* context) {
  for (size_t i = job_count; i-- > 0;) job(context, i);
}

class Case {
 public:
  Case(FuzzInput& input, Arena& arena) : input_(input), arena_(arena) {}

  void run() {
    scene_ = takeScene(input_);
    options_.isa = static_cast<Isa>(takeChoice(input_, 5));
    options_.honour_environment = false;  // the run must not depend on the caller's shell
    const Status created = Plan::create(scene_, options_, &plan_);
    checkStatus(created);
    VERTEXPIPE_FUZZ_CHECK(created.ok() == plan_.valid(), "valid() tells whether create() did");
    if (created) {
      VERTEXPIPE_FUZZ_CHECK(isaSupported(plan_.isa()), "plans use supported ISAs only");
      VERTEXPIPE_FUZZ_CHECK(options_.isa == Isa::kAuto || options_.isa == plan_.isa(),
                            "a requested ISA is honoured or refused");
      VERTEXPIPE_FUZZ_CHECK(std::strlen(plan_.describe()) > 0, "valid plans describe themselves");
    }

    takeFrame();
    vertex_count_ = takeVertexCount();
    morph_cursor_ = placeStreams(input_, arena_, scene_, vertex_count_, &in_, &out_);
    placeMorphTargets();
    slots_ = slotsOf(in_, out_);
    const uint8_t run_mode = input_.byte();
    fillArena(input_, arena_);
    writeSparseIndices();

    scan();
    Binding binding;
    // bind() reads the sparse morph indices (their order and range), and no other stream data.
    const Status bound = checkedCall([&] { return plan_.bind(in_, out_, vertex_count_, &binding); },
                                     morphIndexMask(), false);
    if (!created) {
      VERTEXPIPE_FUZZ_CHECK(!bound, "bind() fails on a plan create() refused");
      runWhole(binding);
      return;
    }
    if (!bound) return;
    checkAcceptedBinding(arena_, slots_, vertex_count_);
    checkAcceptedMorph();
    switch (run_mode % 7) {
      case 0:
        runWhole(binding);
        break;
      case 1: {
        const size_t first = vertex_count_ == 0 ? 0 : input_.take<uint32_t>() % (vertex_count_ + 1);
        runRange(binding, first, input_.take<uint32_t>() % (vertex_count_ - first + 1));
        break;
      }
      case 2:  // past the end, or overflowing first + count
        runRange(binding, input_.take<uint64_t>(), input_.take<uint64_t>());
        break;
      case 3:
        // Without a Bounds argument: refused when the scene asks for bounds.
        VERTEXPIPE_FUZZ_CHECK(!checkedCall([&] { return plan_.run(in_, out_, vertex_count_); },
                                           rangeMask(0, vertex_count_), true) ||
                                  !wantsBounds(),
                              "run(in, out, count) refuses a scene with bounds");
        break;
      case 4:
        splitRun(binding, run_mode >> 3);
        break;
      case 5:
        otherPlanRun(binding);
        break;
      default:
        scalarAgreement(binding);
        break;
    }
  }

 private:
  // The morph targets' streams, after the other streams (so the layout of a case without
  // targets is unchanged): per target the index list (sparse), then the position and normal
  // deltas, each placed as the placer's modes say. A sparse index list placed as needed is
  // `vertex_count / step` entries whose values writeSparseIndices() makes strictly increasing.
  void placeMorphTargets() {
    const uint32_t targets = std::min<uint32_t>(scene_.morph.targets, kMaxMorphTargets);
    if (targets == 0) return;
    const StreamSet::Inputs need = requiredStreams(scene_).in;
    StreamPlacer placer(input_, arena_, vertex_count_);
    placer.skip(morph_cursor_);
    morph_targets_.assign(targets, MorphTarget{});
    index_steps_.assign(targets, 0);
    for (uint32_t k = 0; k < targets; ++k) {
      MorphTarget& t = morph_targets_[k];
      const uint8_t mode = input_.byte();
      if (need.morph_index && mode % 2 == 0) {
        const uint32_t step = 1 + (mode >> 1) % 4;
        index_steps_[k] = step;
        t.index = placer.region<const uint32_t>(vertex_count_ / step);
      } else {
        placer.place(&t.index, need.morph_index);
      }
      for (int c = 0; c < 3; ++c) placer.place(&t.position[c], need.morph_position[c]);
      for (int c = 0; c < 3; ++c) placer.place(&t.normal[c], need.morph_normal[c]);
      for (int c = 0; c < 3; ++c) placer.place(&t.tangent[c], need.morph_tangent[c]);
    }
    in_.morph_targets = morph_targets_.data();
    in_.morph_target_count = input_.byte() < 250 ? targets : targets + 1;
  }

  // The sparse index lists placed as needed: entry e is vertex e * step + offset, so strictly
  // increasing and (with vertex_count / step entries) in range.
  void writeSparseIndices() {
    for (size_t k = 0; k < morph_targets_.size(); ++k) {
      const uint32_t step = index_steps_[k];
      MorphTarget& t = morph_targets_[k];
      if (step == 0 || t.index.data == nullptr) continue;
      auto* index = const_cast<uint32_t*>(t.index.data);
      const uint32_t offset = static_cast<uint32_t>(k) % step;
      for (size_t e = 0; e < t.index.size; ++e) {
        index[e] = static_cast<uint32_t>(e) * step + offset;
      }
    }
  }

  // The bytes of every sparse index list given.
  ByteMask morphIndexMask() const {
    ByteMask bytes(kArenaBytes, 0);
    for (const MorphTarget& t : morph_targets_) {
      if (t.index.data == nullptr || t.index.size == 0) continue;
      const size_t begin = arena_.offsetOf(t.index.data);
      const size_t end = std::min(kArenaBytes, begin + t.index.size * sizeof(uint32_t));
      if (begin < end) std::memset(bytes.data() + begin, 1, end - begin);
    }
    return bytes;
  }

  // What a run of [first, first + count) may read of the morph targets: every index list (the
  // search for a block's entries), and the deltas of the range's vertices (dense) or entries
  // (sparse), as far as each stream reaches.
  ByteMask morphRangeMask(size_t first, size_t count) const {
    ByteMask bytes = morphIndexMask();
    const bool sparse = scene_.morph.form == MorphForm::kSparse;
    for (const MorphTarget& t : morph_targets_) {
      auto allow = [&](const Stream<const float>& d, size_t element) {
        if (d.data == nullptr || element >= d.size) return;
        const size_t at = arena_.offsetOf(d.data) + element * (d.stride == 0 ? 4 : d.stride);
        if (at + 4 <= kArenaBytes) std::memset(bytes.data() + at, 1, 4);
      };
      auto allowElement = [&](size_t element) {
        for (int c = 0; c < 3; ++c) {
          allow(t.position[c], element);
          allow(t.normal[c], element);
          allow(t.tangent[c], element);
        }
      };
      if (!sparse) {
        for (size_t v = first; v < first + count && v < kArenaBytes; ++v) allowElement(v);
      } else if (t.index.data != nullptr) {
        for (size_t e = 0; e < t.index.size && e < kArenaBytes; ++e) {
          if (t.index.data[e] >= first && t.index.data[e] - first < count) allowElement(e);
        }
      }
    }
    return bytes;
  }

  // What bind() accepted of the targets: sparse indices strictly increasing and in range,
  // delta streams long enough, no output element on a morph stream's bytes.
  void checkAcceptedMorph() const {
    if (morph_targets_.empty()) return;
    const bool sparse = scene_.morph.form == MorphForm::kSparse;
    ByteMask morph_bytes(kArenaBytes, 0);
    for (const MorphTarget& t : morph_targets_) {
      size_t entries = vertex_count_;
      if (sparse) {
        entries = t.index.size;
        for (size_t e = 0; e < t.index.size; ++e) {
          VERTEXPIPE_FUZZ_CHECK(t.index.data[e] < vertex_count_, "accepted indices are in range");
          VERTEXPIPE_FUZZ_CHECK(e == 0 || t.index.data[e] > t.index.data[e - 1],
                                "accepted indices are strictly increasing");
        }
      }
      // The elements a run reads: the index list, and the first `entries` deltas.
      auto mark = [&](const auto& stream, size_t elements) {
        if (stream.data == nullptr) return;
        const size_t begin = arena_.offsetOf(stream.data);
        const size_t end = std::min(kArenaBytes, begin + elements * sizeof(*stream.data));
        if (begin < end) std::memset(morph_bytes.data() + begin, 1, end - begin);
      };
      mark(t.index, t.index.size);
      for (int c = 0; c < 3; ++c) {
        for (const Stream<const float>* d : {&t.position[c], &t.normal[c], &t.tangent[c]}) {
          VERTEXPIPE_FUZZ_CHECK(d->data == nullptr ? d->size == 0 : d->size >= entries,
                                "accepted morph deltas are empty or long enough");
          mark(*d, std::min(d->size, entries));
        }
      }
    }
    const ByteMask outputs = rangeBytes(arena_, slots_, 0, vertex_count_, false, true);
    for (size_t i = 0; i < kArenaBytes; ++i) {
      VERTEXPIPE_FUZZ_CHECK(!(outputs[i] && morph_bytes[i]), "accepted outputs overlap no target");
    }
  }

  void takeMorphWeights(uint8_t mode) {
    const uint32_t targets = std::min<uint32_t>(scene_.morph.targets, kMaxMorphTargets);
    morph_weights_.clear();
    for (uint32_t k = 0; k < targets; ++k) {
      const uint8_t b = input_.byte();
      // Mostly [-2, 2) with exact zeros among them; sometimes a raw float (NaN, Inf, huge).
      morph_weights_.push_back(b < 200 ? (b - 100) / 50.0f : b < 250 ? 0.0f : input_.take<float>());
    }
    if (targets > 0) {
      frame_.morph_weights = morph_weights_.data();
      frame_.morph_weight_count = mode % 64 == 13 ? targets + 1 : targets;
    }
  }

  void takeFrame() {
    const uint8_t mode = input_.byte();
    size_t bones = std::min<size_t>(scene_.bone_count, kMaxFrameBones);
    if (mode % 16 == 15) bones = input_.take<uint16_t>();
    palette_.resize(bones);
    for (glm::mat4& m : palette_) m = takeMatrix(input_);
    frame_.bones = (mode % 32 == 14) ? nullptr : palette_.data();
    frame_.bone_count = bones;
    frame_.world = takeMatrix(input_);
    frame_.view = takeMatrix(input_);
    frame_.projection = takeMatrix(input_);
    frame_.texture = takeMatrix(input_);
    takeMorphWeights(mode);
    // Usually one call; sometimes none, or a second one with a palette one bone short (or a
    // null one) whose failure must not break the frame already set.
    const int calls = mode < 224 ? 1 : mode < 240 ? 0 : 2;
    for (int i = 0; i < calls; ++i) {
      FrameConstants frame = frame_;
      if (i == 1 && frame.bone_count == 0) frame = {nullptr, 1};
      if (i == 1 && frame.bone_count > 0) --frame.bone_count;
      const Status s = plan_.setFrame(frame);
      checkStatus(s);
      VERTEXPIPE_FUZZ_CHECK(plan_.valid() || !s, "setFrame() fails on an invalid plan");
      VERTEXPIPE_FUZZ_CHECK(scene_.influences == 0 || frame.bone_count == scene_.bone_count || !s,
                            "setFrame() refuses a palette of the wrong size");
      VERTEXPIPE_FUZZ_CHECK(scene_.influences == 0 || frame.bones != nullptr || !s,
                            "setFrame() refuses a null palette");
      if (s) prepared_frame_ = frame;
      frame_set_ = frame_set_ || s.ok();
    }
  }

  size_t takeVertexCount() {
    const uint8_t mode = input_.byte();
    if (mode < 248) return input_.take<uint16_t>() % (kMaxSmallVertexCount + 1);
    if (mode < 252) return std::numeric_limits<size_t>::max() / (mode - 246);
    return input_.take<uint64_t>();
  }

  ByteMask rangeMask(size_t first, size_t count, bool inputs = true, bool outputs = true) const {
    ByteMask bytes = rangeBytes(arena_, slots_, first, count, inputs, outputs);
    if (inputs && !morph_targets_.empty()) {
      const ByteMask morph = morphRangeMask(first, count);
      for (size_t i = 0; i < kArenaBytes; ++i) bytes[i] |= morph[i];
    }
    return bytes;
  }

  // Runs `call` with only `allowed` unpoisoned. On failure the arena must be unchanged; on
  // success only the output bytes of `allowed` may change (when `writes` says it may write).
  template <class Call>
  Status checkedCall(Call call, const ByteMask& allowed, bool writes) {
    const std::vector<uint8_t> before = arena_.snapshot();
    arena_.allow(allowed);
    const Status s = call();
    arena_.allowAll();
    checkStatus(s);
    const std::vector<uint8_t> after = arena_.snapshot();
    if (before == after) return s;
    for (size_t i = 0; i < kArenaBytes; ++i) {
      if (before[i] == after[i]) continue;
      VERTEXPIPE_FUZZ_CHECK(s.ok() && writes, "a failed call leaves every buffer untouched");
      VERTEXPIPE_FUZZ_CHECK(allowed[i], "a run writes inside its output range only");
    }
    return s;
  }

  void scan() {
    SkinningReport report;
    const bool readable = vertex_count_ <= kArenaBytes;
    const Status s = checkedCall(
        [&] { return scanSkinning(scene_, in_, vertex_count_, &report); },
        readable ? rangeMask(0, vertex_count_, true, false) : ByteMask(kArenaBytes, 0), false);
    if (!s) return;
    VERTEXPIPE_FUZZ_CHECK(report.vertices == vertex_count_, "the scan covers every vertex");
    VERTEXPIPE_FUZZ_CHECK(report.clean() == (report.first_bad_vertex == SIZE_MAX),
                          "first_bad_vertex is set exactly when something is bad");
    VERTEXPIPE_FUZZ_CHECK(report.clean() || report.first_bad_vertex < vertex_count_,
                          "first_bad_vertex is a vertex");
  }

  bool wantsBounds() const { return scene_.bounds == BoundsSpace::kCamera; }

  // A valid range only opens its own bytes; an invalid one opens nothing and must fail. With
  // bounds, *box gets the range's box (or is checked against the positions, box == nullptr).
  Status runRange(const Binding& binding, size_t first, size_t count, Bounds* box = nullptr) {
    const bool valid = first <= vertex_count_ && count <= vertex_count_ - first;
    Bounds own_box;
    Bounds* bounds = wantsBounds() ? (box != nullptr ? box : &own_box) : nullptr;
    const Status s = checkedCall([&] { return plan_.run(binding, first, count, bounds); },
                                 valid ? rangeMask(first, count) : ByteMask(kArenaBytes, 0), true);
    VERTEXPIPE_FUZZ_CHECK(valid || !s, "run() refuses a range past the vertex count");
    VERTEXPIPE_FUZZ_CHECK(frame_set_ || !s, "run() fails before a successful setFrame()");
    if (s && wantsBounds()) {
      const Status without = checkedCall([&] { return plan_.run(binding, first, count); },
                                         ByteMask(kArenaBytes, 0), true);
      VERTEXPIPE_FUZZ_CHECK(without.code == ErrorCode::kNullStream,
                            "run() without a Bounds fails when the scene asks for bounds");
      checkBox(binding, first, count, *bounds);
    }
    return s;
  }

  // The box of P_c over [first, first + count): from the written positions, or from a second
  // plan on the same ISA with a position output (the transform computes P_c the same way).
  void checkBox(const Binding& binding, size_t first, size_t count, const Bounds& box) {
    if (box_checks_++ >= 4) return;  // enough per case: a second plan per range is slow
    std::vector<float> computed[3];
    Stream<float> position[3];
    for (int c = 0; c < 3; ++c) position[c] = binding.out.position[c];
    std::vector<float> extra[4 + 3 + 4 + 4 + 3];
    if (position[0].data == nullptr) {
      SceneDesc scene = scene_;
      scene.outputs |= kOutputPosition;
      scene.bounds = BoundsSpace::kNone;
      PlanOptions options;
      options.isa = plan_.isa();
      Plan other;
      VERTEXPIPE_FUZZ_CHECK(Plan::create(scene, options, &other).ok(),
                            "a bounds scene with a position output is valid");
      if (!other.setFrame(prepared_frame_)) return;
      const StreamSet::Outputs need = requiredStreams(scene).out;
      OutputStreams out;
      for (int c = 0; c < 3; ++c) {
        computed[c].assign(std::max<size_t>(vertex_count_, 1), 0.0f);
        out.position[c] = {computed[c].data(), vertex_count_};
        position[c] = out.position[c];
      }
      auto allocate = [&](Stream<float>* streams, const bool* needed, int n,
                          std::vector<float>* at) {
        for (int c = 0; c < n; ++c) {
          if (!needed[c]) continue;
          at[c].assign(std::max<size_t>(vertex_count_, 1), 0.0f);
          streams[c] = {at[c].data(), vertex_count_};
        }
      };
      allocate(out.clip, need.clip, 4, extra);
      allocate(out.normal, need.normal, 3, extra + 4);
      allocate(out.texcoord, need.texcoord, 4, extra + 7);
      allocate(out.tangent, need.tangent, 4, extra + 11);
      allocate(out.bitangent, need.bitangent, 3, extra + 15);
      const Status s = other.run(binding.in, out, vertex_count_);
      VERTEXPIPE_FUZZ_CHECK(s.ok(), "the same scene with a position output runs");
      if (!s) return;
    }
    Bounds want;
    for (size_t i = first; i < first + count; ++i) {
      for (int c = 0; c < 3; ++c) {
        const float v = position[c][i];
        if (std::isnan(v)) continue;
        want.min[c] = std::min(want.min[c], v);
        want.max[c] = std::max(want.max[c], v);
      }
    }
    for (int c = 0; c < 3; ++c) {
      VERTEXPIPE_FUZZ_CHECK(want.min[c] == box.min[c], "the box's min is the least component");
      VERTEXPIPE_FUZZ_CHECK(want.max[c] == box.max[c], "the box's max is the greatest component");
      VERTEXPIPE_FUZZ_CHECK(!(box.min[c] == 0.0f && std::signbit(box.min[c])) &&
                                !(box.max[c] == 0.0f && std::signbit(box.max[c])),
                            "zero bounds are +0");
    }
  }

  static bool sameBox(const Bounds& a, const Bounds& b) {
    return std::memcmp(&a, &b, sizeof(Bounds)) == 0;
  }

  Status runWhole(const Binding& binding) { return runRange(binding, 0, binding.vertex_count); }

  // Two ranges and runParallel() must reproduce the bytes of one whole run.
  void splitRun(const Binding& binding, size_t job_count) {
    Bounds whole_box;
    if (!runRange(binding, 0, vertex_count_, &whole_box)) return;
    const ByteMask outputs = rangeMask(0, vertex_count_, false, true);
    const std::vector<uint8_t> whole = outputBytes(arena_, outputs);
    if (whole.empty()) return;

    scribble(outputs, 0xa5);
    const size_t split = input_.take<uint16_t>() % (vertex_count_ + 1);
    Bounds head, tail;
    VERTEXPIPE_FUZZ_CHECK(runRange(binding, 0, split, &head).ok() &&
                              runRange(binding, split, vertex_count_ - split, &tail).ok(),
                          "valid ranges of a bound mesh run");
    VERTEXPIPE_FUZZ_CHECK(outputBytes(arena_, outputs) == whole,
                          "two ranges give the bytes of one run");
    if (wantsBounds()) {
      head.merge(tail);
      VERTEXPIPE_FUZZ_CHECK(sameBox(head, whole_box), "two ranges' boxes merge to the whole box");
    }

    scribble(outputs, 0x5a);
    Bounds parallel_box;
    Bounds* parallel_bounds = wantsBounds() ? &parallel_box : nullptr;
    const Status parallel = checkedCall(
        [&] {
          return runParallel(plan_, binding, job_count, serialSubmitter, nullptr, parallel_bounds);
        },
        rangeMask(0, vertex_count_), true);
    VERTEXPIPE_FUZZ_CHECK(job_count == 0 || parallel.ok(), "runParallel() runs a valid binding");
    if (parallel) {
      VERTEXPIPE_FUZZ_CHECK(outputBytes(arena_, outputs) == whole,
                            "runParallel() gives the bytes of one run");
      VERTEXPIPE_FUZZ_CHECK(!wantsBounds() || sameBox(parallel_box, whole_box),
                            "runParallel() gives the box of one run");
    }

    // The frame that made the whole run, prepared into a pose of its own.
    Pose pose;
    VERTEXPIPE_FUZZ_CHECK(plan_.prepare(prepared_frame_, &pose).ok(),
                          "the plan's frame prepares a pose");
    scribble(outputs, 0x3c);
    Bounds posed_box;
    const Status posed = checkedCall(
        [&] {
          return plan_.run(pose, binding, 0, vertex_count_, wantsBounds() ? &posed_box : nullptr);
        },
        rangeMask(0, vertex_count_), true);
    VERTEXPIPE_FUZZ_CHECK(!wantsBounds() || sameBox(posed_box, whole_box),
                          "a prepared pose gives the box of the plan's own");
    VERTEXPIPE_FUZZ_CHECK(posed.ok() && outputBytes(arena_, outputs) == whole,
                          "a prepared pose gives the bytes of the plan's own");
  }

  void otherPlanRun(const Binding& binding) {
    Plan other;
    if (!Plan::create(scene_, options_, &other) || !other.setFrame(frame_)) return;
    const Status s = checkedCall([&] { return other.run(binding, 0, vertex_count_); },
                                 ByteMask(kArenaBytes, 0), true);
    VERTEXPIPE_FUZZ_CHECK(!s, "run() refuses another plan's binding");
  }

  void scalarAgreement(const Binding& binding) {
    if (scene_.precision != Precision::kDeterministic || plan_.isa() == Isa::kScalar) {
      runWhole(binding);
      return;
    }
    Plan scalar;
    PlanOptions scalar_options = options_;
    scalar_options.isa = Isa::kScalar;
    VERTEXPIPE_FUZZ_CHECK(Plan::create(scene_, scalar_options, &scalar).ok(),
                          "a scene valid on one ISA is valid on the scalar one");
    if (!scalar.setFrame(frame_) || !runWhole(binding)) return;
    const ByteMask outputs = rangeMask(0, vertex_count_, false, true);
    const std::vector<uint8_t> simd = outputBytes(arena_, outputs);
    scribble(outputs, 0xa5);
    Bounds box;
    const Status s = checkedCall(
        [&] {
          Binding scalar_binding;
          const Status bound = scalar.bind(in_, out_, vertex_count_, &scalar_binding);
          if (!bound) return bound;
          return scalar.run(scalar_binding, 0, vertex_count_, wantsBounds() ? &box : nullptr);
        },
        rangeMask(0, vertex_count_), true);
    VERTEXPIPE_FUZZ_CHECK(s.ok(), "the scalar plan runs what the other plan ran");
    VERTEXPIPE_FUZZ_CHECK(sameValues(outputBytes(arena_, outputs), simd),
                          "deterministic precision gives the same values on every ISA");
  }

  void scribble(const ByteMask& mask, uint8_t value) {
    for (size_t i = 0; i < kArenaBytes; ++i) {
      if (mask[i]) arena_.data()[i] = value;
    }
  }

  FuzzInput& input_;
  Arena& arena_;
  SceneDesc scene_;
  PlanOptions options_;
  Plan plan_;
  std::vector<glm::mat4> palette_;
  FrameConstants frame_;
  FrameConstants prepared_frame_;  // the last frame setFrame() accepted
  bool frame_set_ = false;
  size_t vertex_count_ = 0;
  int box_checks_ = 0;
  InputStreams in_;
  OutputStreams out_;
  std::vector<Slot> slots_;
  std::vector<MorphTarget> morph_targets_;
  std::vector<uint32_t> index_steps_;  // per target: the step of its written indices, or 0
  std::vector<float> morph_weights_;
  size_t morph_cursor_ = 0;  // the arena bytes the other streams' regions use
};

}  // namespace
}  // namespace vertexpipe::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vertexpipe::fuzz::FuzzInput input(data, size);
  vertexpipe::fuzz::Arena arena;
  vertexpipe::fuzz::Case(input, arena).run();
  return 0;
}
