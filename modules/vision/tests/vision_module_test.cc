// vision.pad through the runtime: a frame of the wrong size, a truncated frame and a frame
// without a usable estimate are each rejected and counted; a good frame with the pad in view
// gives a measurement.
#include <gtest/gtest.h>

#include "modules/estimator/msgs.h"
#include "modules/io/msgs.h"
#include "modules/sim/core/camera.h"
#include "modules/vision/msgs.h"
#include "modules/vision/vision_module.h"
#include "runtime/graph.h"

namespace roost::vision {
namespace {

TEST(VisionModule, BadFramesAreRejectedAndCountedAndAGoodOneMeasures) {
  ModuleRegistry r;
  RegisterModules(&r);
  auto g = Graph::Build(ParseSchedule(R"(
schedule: t
inputs: [{name: camera, type: roost.io.CameraFrame}, {name: nav, type: roost.estimator.NavState}]
instances:
  - {name: vision, module: vision.pad, rate_hz: 20}
connections:
  - {from: input.camera, to: vision.camera}
  - {from: input.nav, to: vision.nav}
)", "t.yaml"), r, 1);
  // A level vehicle 2 m above the bundle's middle, estimate ok.
  estimator::NavState nav;
  nav.status = 2;
  nav.p_WB_m = Eigen::Vector3d(0.05, 0.6, 2.0);
  sim::CameraModel cam;
  sim::PadScene scene;
  sim::GroundRenderer renderer(cam, scene, 3);
  io::CameraFrame good;
  good.width = 752;
  good.height = 480;
  good.pixels.bytes.resize(752 * 480);
  renderer.Render(nav.p_WB_m + cam.p_BC_m, cam.R_BC, 2.0, 1.0, 1,
                  reinterpret_cast<uint8_t*>(good.pixels.bytes.data()));
  io::CameraFrame small = good;
  small.width = 640;  // does not match the intrinsics
  io::CameraFrame truncated = good;
  truncated.pixels.bytes.resize(1000);
  estimator::NavState lost = nav;
  lost.status = 4;
  int64_t tick = 0;
  auto feed = [&](const io::CameraFrame& f, const estimator::NavState& n) {
    io::CameraFrame fr = f;
    fr.t_ns = tick * 1'000'000;
    for (int k = 0; k < 50; ++k, ++tick) {  // one 20 Hz period, the frame written on its first tick
      g->BeginTick(tick);
      if (k == 0) g->WriteInput(0, &fr, tick);
      g->WriteInput(1, &n, tick);
      g->Step(tick);
    }
  };
  feed(small, nav);
  feed(truncated, nav);
  feed(good, lost);
  feed(good, nav);
  const auto* st = g->FindValue<VisionStatus>("vision.status");
  const auto* pad = g->FindValue<PadEstimate>("vision.pad");
  ASSERT_TRUE(st && pad);
  EXPECT_EQ(st->frames, 4);
  EXPECT_EQ(st->frames_rejected, 2);
  EXPECT_EQ(st->frames_without_nav, 1);
  EXPECT_EQ(pad->accepted, 1);
  EXPECT_GE(pad->tags_seen, 3);
  EXPECT_LT(pad->p_WP_m.head<2>().norm(), 0.02);  // the landing point is the site origin
}

}  // namespace
}  // namespace roost::vision
