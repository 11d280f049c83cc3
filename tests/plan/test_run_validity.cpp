// SPDX-License-Identifier: MIT
// setFrame() and run() validation: frame/scene mismatches, readiness, foreign bindings and bad
// ranges. A failed call writes nothing: outputs filled with a sentinel stay byte-identical.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "plan_test_util.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

using plantest::kSentinel;
using plantest::MeshBuffers;

class RunValidity : public ::testing::Test {
 protected:
  static constexpr size_t kVertices = 100;
  void SetUp() override {
    scene_ = plantest::fullScene(8);
    scene_.outputs |= kOutputClip | kOutputNormal;
    bones_ = plantest::makeBones(8);
    ASSERT_TRUE(Plan::create(scene_, {}, &plan_));
  }
  bool outputsUntouched(const MeshBuffers& mesh) {
    for (float f : mesh.outputBytes()) {
      if (std::memcmp(&f, &kSentinel, sizeof f) != 0) return false;
    }
    return true;
  }
  SceneDesc scene_;
  std::vector<glm::mat4> bones_;
  Plan plan_;
};

TEST_F(RunValidity, FrameBeforeCreate) {
  Plan empty;
  EXPECT_EQ(empty.setFrame(plantest::makeFrame(scene_, bones_)).code, ErrorCode::kPlanNotReady);
}

TEST_F(RunValidity, FrameMismatches) {
  {
    FrameConstants f = plantest::makeFrame(scene_, bones_);
    f.bones = nullptr;
    const Status s = plan_.setFrame(f);
    EXPECT_EQ(s.code, ErrorCode::kInvalidFrame);
    EXPECT_STREQ(s.field, "frame.bones");
  }
  {
    FrameConstants f = plantest::makeFrame(scene_, bones_);
    f.bone_count = 7;
    const Status s = plan_.setFrame(f);
    EXPECT_EQ(s.code, ErrorCode::kInvalidFrame);
    EXPECT_STREQ(s.field, "frame.bone_count");
    EXPECT_EQ(s.value, 7u);
  }
  {
    FrameConstants f = plantest::makeFrame(scene_, bones_);
    f.bone_count = 9;
    EXPECT_EQ(plan_.setFrame(f).code, ErrorCode::kInvalidFrame);
  }
  {
    // A palette for a scene without skinning is a setup bug, not something to ignore.
    SceneDesc rigid;
    Plan plan;
    ASSERT_TRUE(Plan::create(rigid, {}, &plan));
    FrameConstants f = plantest::makeFrame(rigid, bones_);
    EXPECT_TRUE(plan.setFrame(f));
    f.bones = bones_.data();
    f.bone_count = bones_.size();
    const Status s = plan.setFrame(f);
    EXPECT_EQ(s.code, ErrorCode::kInvalidFrame);
    EXPECT_STREQ(s.field, "frame.bones");
    f.bones = nullptr;
    EXPECT_STREQ(plan.setFrame(f).field, "frame.bone_count");
  }
}

TEST_F(RunValidity, RunBeforeSetFrameWritesNothing) {
  MeshBuffers mesh(scene_, kVertices);
  Binding binding;
  ASSERT_TRUE(plan_.bind(mesh.in(), mesh.out(), kVertices, &binding));
  const Status s = plan_.run(binding, 0, kVertices);
  EXPECT_EQ(s.code, ErrorCode::kPlanNotReady);
  EXPECT_STREQ(s.field, "pose");
  EXPECT_STREQ(s.message, "setFrame() has not been called");
  EXPECT_TRUE(outputsUntouched(mesh));
  // A rejected frame does not make the plan ready either.
  FrameConstants bad = plantest::makeFrame(scene_, bones_);
  bad.bones = nullptr;
  EXPECT_FALSE(plan_.setFrame(bad));
  EXPECT_EQ(plan_.run(binding, 0, kVertices).code, ErrorCode::kPlanNotReady);
  EXPECT_TRUE(outputsUntouched(mesh));
}

TEST_F(RunValidity, ForeignOrDefaultBindingWritesNothing) {
  ASSERT_TRUE(plan_.setFrame(plantest::makeFrame(scene_, bones_)));
  MeshBuffers mesh(scene_, kVertices);
  Plan other;
  ASSERT_TRUE(Plan::create(scene_, {}, &other));
  Binding foreign;
  ASSERT_TRUE(other.bind(mesh.in(), mesh.out(), kVertices, &foreign));
  Status s = plan_.run(foreign, 0, kVertices);
  EXPECT_EQ(s.code, ErrorCode::kPlanNotReady);
  EXPECT_STREQ(s.field, "binding.plan_id");
  s = plan_.run(Binding{}, 0, 0);
  EXPECT_STREQ(s.field, "binding.plan_id");
  EXPECT_TRUE(outputsUntouched(mesh));
}

TEST_F(RunValidity, BadRangesWriteNothing) {
  ASSERT_TRUE(plan_.setFrame(plantest::makeFrame(scene_, bones_)));
  MeshBuffers mesh(scene_, kVertices);
  Binding binding;
  ASSERT_TRUE(plan_.bind(mesh.in(), mesh.out(), kVertices, &binding));
  struct Range {
    size_t first, count;
    const char* field;
  };
  for (const Range& r : {Range{kVertices + 1, 0, "first"}, Range{0, kVertices + 1, "count"},
                         Range{kVertices - 3, 4, "count"}, Range{1, SIZE_MAX, "count"},
                         Range{SIZE_MAX, 2, "first"}}) {
    SCOPED_TRACE(std::to_string(r.first) + "+" + std::to_string(r.count));
    const Status s = plan_.run(binding, r.first, r.count);
    EXPECT_EQ(s.code, ErrorCode::kInvalidRange);
    EXPECT_STREQ(s.field, r.field);
  }
  EXPECT_TRUE(outputsUntouched(mesh));
  // Empty ranges anywhere up to the end are fine and touch nothing.
  EXPECT_TRUE(plan_.run(binding, 0, 0));
  EXPECT_TRUE(plan_.run(binding, kVertices, 0));
  EXPECT_TRUE(outputsUntouched(mesh));
}

TEST_F(RunValidity, RangeWritesOnlyItsVertices) {
  ASSERT_TRUE(plan_.setFrame(plantest::makeFrame(scene_, bones_)));
  MeshBuffers mesh(scene_, kVertices);
  Binding binding;
  ASSERT_TRUE(plan_.bind(mesh.in(), mesh.out(), kVertices, &binding));
  const size_t first = 13, count = 29;
  ASSERT_TRUE(plan_.run(binding, first, count));
  for (const auto* group : {mesh.out_position, mesh.out_normal}) {
    for (int c = 0; c < 3; ++c) {
      for (size_t v = 0; v < kVertices; ++v) {
        const bool inside = v >= first && v < first + count;
        EXPECT_EQ(group[c][v] == kSentinel, !inside) << "component " << c << " vertex " << v;
      }
    }
  }
}

TEST_F(RunValidity, WholeMeshRunChecksStreams) {
  ASSERT_TRUE(plan_.setFrame(plantest::makeFrame(scene_, bones_)));
  MeshBuffers mesh(scene_, kVertices);
  InputStreams in = mesh.in();
  in.normal[1].size = 10;
  const Status s = plan_.run(in, mesh.out(), kVertices);
  EXPECT_EQ(s.code, ErrorCode::kShortStream);
  EXPECT_STREQ(s.field, "in.normal[1]");
  EXPECT_TRUE(outputsUntouched(mesh));
  EXPECT_TRUE(plan_.run(mesh.in(), mesh.out(), kVertices));
  EXPECT_FALSE(outputsUntouched(mesh));
}

TEST_F(RunValidity, MovedPlanKeepsWorking) {
  ASSERT_TRUE(plan_.setFrame(plantest::makeFrame(scene_, bones_)));
  const std::string description = plan_.describe();
  Plan moved(std::move(plan_));
  EXPECT_FALSE(plan_.valid());  // NOLINT(bugprone-use-after-move): the moved-from state is API
  EXPECT_STREQ(plan_.describe(), "");
  EXPECT_EQ(description, moved.describe());
  MeshBuffers mesh(scene_, kVertices);
  EXPECT_TRUE(moved.run(mesh.in(), mesh.out(), kVertices));
  Plan assigned;
  assigned = std::move(moved);
  EXPECT_TRUE(assigned.valid());
  EXPECT_TRUE(assigned.run(mesh.in(), mesh.out(), kVertices));
  EXPECT_EQ(plan_.run(mesh.in(), mesh.out(), kVertices).code, ErrorCode::kPlanNotReady);
}

}  // namespace
}  // namespace vertexpipe
