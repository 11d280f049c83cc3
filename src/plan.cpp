// SPDX-License-Identifier: MIT
// The plan: everything between the public API and the per-ISA stages. create() validates the
// scene (scene_validation.cpp) and picks its stages (pipeline.cpp); prepare() fills a pose
// (pose.cpp); bind() checks the streams once (stream_checks.cpp); run() only checks the range,
// sets MXCSR and runs the pipeline.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <new>

#include "cpu.h"
#include "fp_state.h"
#include "pipeline.h"
#include "plan_description.h"
#include "pose.h"
#include "scene_validation.h"
#include "status_helpers.h"
#include "stream_checks.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

using detail::fail;
using detail::kOkStatus;

std::atomic<uint64_t> g_next_plan_id{1};

const SceneDesc kDefaultScene{};

}  // namespace

struct Plan::Impl {
  SceneDesc scene;
  Isa isa = Isa::kScalar;
  detail::Pipeline pipeline;
  detail::PaletteLayout layout;
  bool flush_denormals = false;
  uint64_t id = 0;
  Pose own_pose;  // setFrame() and run(binding, ...)
  char description[384] = {};
};

Plan::Plan() = default;
Plan::~Plan() { delete impl_; }
Plan::Plan(Plan&& other) noexcept : impl_(other.impl_) { other.impl_ = nullptr; }
Plan& Plan::operator=(Plan&& other) noexcept {
  if (this != &other) {
    delete impl_;
    impl_ = other.impl_;
    other.impl_ = nullptr;
  }
  return *this;
}

Status Plan::create(const SceneDesc& scene, const PlanOptions& options, Plan* out) {
  if (out == nullptr) return fail(ErrorCode::kInvalidScene, "out", "null Plan pointer");
  if (Status s = detail::validateScene(scene); !s) return s;
  Isa isa = Isa::kScalar;
  if (Status s = detail::chooseIsa(options, &isa); !s) return s;

  const detail::StageKey key = detail::stageKey(scene);
  const detail::Pipeline pipeline = detail::makePipeline(*detail::stageTable(isa), key, scene);

  Impl* impl = new (std::nothrow) Impl;
  if (impl == nullptr) return fail(ErrorCode::kOutOfMemory, "plan", "cannot allocate the plan");
  impl->scene = scene;
  impl->isa = isa;
  impl->pipeline = pipeline;
  impl->layout = detail::paletteLayout(scene, key);
  // The plan's own pose gets its storage now, so that setFrame() never allocates.
  if (Status s = detail::reservePose(impl->layout, &impl->own_pose.impl_); !s) {
    delete impl;
    return s;
  }
  impl->flush_denormals =
      scene.precision == Precision::kFast || scene.precision == Precision::kRefined;
  impl->id = g_next_plan_id.fetch_add(1, std::memory_order_relaxed);
  detail::describePlan(scene, isa, key, impl->description, sizeof(impl->description));

  delete out->impl_;
  out->impl_ = impl;
  return kOkStatus;
}

Status Plan::prepare(const FrameConstants& frame, Pose* pose) const {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  if (pose == nullptr) return fail(ErrorCode::kInvalidFrame, "pose", "null Pose pointer");
  const SceneDesc& scene = impl_->scene;
  if (scene.influences > 0) {
    if (frame.bones == nullptr) {
      return fail(ErrorCode::kInvalidFrame, "frame.bones", "null palette for a skinned scene");
    }
    if (frame.bone_count != scene.bone_count) {
      return fail(ErrorCode::kInvalidFrame, "frame.bone_count", "must equal scene.bone_count",
                  frame.bone_count);
    }
  } else {
    if (frame.bones != nullptr || frame.bone_count != 0) {
      return fail(ErrorCode::kInvalidFrame,
                  frame.bones != nullptr ? "frame.bones" : "frame.bone_count",
                  "palette given for a scene without skinning (influences == 0)", frame.bone_count);
    }
  }
  const uint32_t targets = scene.morph.targets;
  if (targets > 0) {
    if (frame.morph_weights == nullptr) {
      return fail(ErrorCode::kInvalidFrame, "frame.morph_weights",
                  "null weights for a scene with morph targets");
    }
    if (frame.morph_weight_count != targets) {
      return fail(ErrorCode::kInvalidFrame, "frame.morph_weight_count",
                  "must equal scene.morph.targets", frame.morph_weight_count);
    }
    for (uint32_t k = 0; k < targets; ++k) {
      // A NaN or Inf weight would poison every vertex the target touches, and a dense
      // target's zero deltas too; it is a caller bug to report, not data to pass on.
      if (!std::isfinite(frame.morph_weights[k])) {
        return fail(ErrorCode::kInvalidFrame, "frame.morph_weights",
                    "a morph weight is NaN or infinite (value: the target)", k);
      }
    }
  } else if (frame.morph_weights != nullptr || frame.morph_weight_count != 0) {
    return fail(ErrorCode::kInvalidFrame,
                frame.morph_weights != nullptr ? "frame.morph_weights" : "frame.morph_weight_count",
                "morph weights given for a scene without morph targets", frame.morph_weight_count);
  }
  const detail::PaletteLayout& layout = impl_->layout;
  if (Status s = detail::reservePose(layout, &pose->impl_); !s) return s;

  detail::fillPose(frame, layout, pose->impl_);
  return kOkStatus;
}

Status Plan::setFrame(const FrameConstants& frame) {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  return prepare(frame, &impl_->own_pose);
}

Status Plan::bind(const InputStreams& in, const OutputStreams& out, size_t vertex_count,
                  Binding* binding) const {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  if (binding == nullptr) return fail(ErrorCode::kNullStream, "binding", "null Binding pointer");
  if (vertex_count > SIZE_MAX / sizeof(float)) {
    return fail(ErrorCode::kSizeOverflow, "vertex_count",
                "vertex count times 4 bytes does not fit in size_t", vertex_count);
  }
  if (Status s = detail::checkStreams(impl_->scene, in, out, vertex_count); !s) return s;
  binding->in = in;
  binding->out = out;
  binding->vertex_count = vertex_count;
  char* vertex = nullptr;
  size_t stride = 0;
  binding->whole_lines = detail::wholeLineLayout(out, &vertex, &stride);
  binding->plan_id = impl_->id;
  return kOkStatus;
}

Status Plan::run(const Pose& pose, const Binding& binding, size_t first, size_t count) const {
  return run(pose, binding, first, count, nullptr);
}

Status Plan::run(const Pose& pose, const Binding& binding, size_t first, size_t count,
                 Bounds* bounds) const {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  // Like a stream: given exactly when the scene asks for it, so a forgotten box is an error.
  if (impl_->pipeline.key.bounds && bounds == nullptr) {
    return fail(ErrorCode::kNullStream, "bounds",
                "the scene asks for bounds (scene.bounds): pass a Bounds to run()");
  }
  if (!impl_->pipeline.key.bounds && bounds != nullptr) {
    return fail(ErrorCode::kUnexpectedStream, "bounds",
                "bounds given but scene.bounds is kNone (pass nullptr)");
  }
  if (binding.plan_id != impl_->id) {
    return fail(ErrorCode::kPlanNotReady, "binding.plan_id",
                "binding was not made by this plan's bind()", binding.plan_id);
  }
  if (first > binding.vertex_count) {
    return fail(ErrorCode::kInvalidRange, "first", "first is past the bound vertex count", first);
  }
  if (count > binding.vertex_count - first) {
    return fail(ErrorCode::kInvalidRange, "count", "first + count exceeds the bound vertex count",
                count);
  }
  if (!pose.ready()) {
    return fail(ErrorCode::kPlanNotReady, "pose",
                &pose == &impl_->own_pose ? "setFrame() has not been called"
                                          : "pose has not been prepared (Plan::prepare)");
  }
  if (!(pose.impl_->layout == impl_->layout)) {
    return fail(ErrorCode::kInvalidFrame, "pose",
                "pose was prepared for another palette layout (bone count, normal mode or morph "
                "target count)",
                pose.impl_->layout.bone_count);
  }
  if (count == 0) {
    if (bounds != nullptr) *bounds = Bounds{};
    return kOkStatus;
  }

  detail::ScopedMxcsr fp_state(impl_->flush_denormals);
  detail::runPipeline(impl_->pipeline, pose.impl_->frame, binding, first, count, bounds);
  return kOkStatus;
}

Status Plan::run(const Binding& binding, size_t first, size_t count) const {
  return run(binding, first, count, nullptr);
}

Status Plan::run(const Binding& binding, size_t first, size_t count, Bounds* bounds) const {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  return run(impl_->own_pose, binding, first, count, bounds);
}

Status Plan::run(const InputStreams& in, const OutputStreams& out, size_t vertex_count) const {
  Binding binding;
  if (Status s = bind(in, out, vertex_count, &binding); !s) return s;
  return run(binding, 0, vertex_count);
}

const char* Plan::describe() const { return impl_ == nullptr ? "" : impl_->description; }
bool Plan::valid() const { return impl_ != nullptr; }
Isa Plan::isa() const { return impl_ == nullptr ? Isa::kAuto : impl_->isa; }
const SceneDesc& Plan::scene() const { return impl_ == nullptr ? kDefaultScene : impl_->scene; }

}  // namespace vertexpipe
