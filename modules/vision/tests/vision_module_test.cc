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

// vision.pad alone, fed through inputs 0 (camera) and 1 (nav).
std::unique_ptr<Graph> VisionGraph() {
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
  return g;
}

// A level vehicle 2 m above the bundle's middle, estimate ok, and the full frame it sees.
estimator::NavState LevelOverThePad() {
  estimator::NavState nav;
  nav.status = 2;
  nav.p_WB_m = Eigen::Vector3d(0.05, 0.6, 2.0);
  return nav;
}
io::CameraFrame ViewFrom(const estimator::NavState& nav) {
  sim::CameraModel cam;
  sim::GroundRenderer renderer(cam, sim::PadScene{}, 3);
  io::CameraFrame f;
  f.width = 752;
  f.height = 480;
  f.pixels.bytes.resize(752 * 480);
  renderer.Render(nav.p_WB_m + cam.p_BC_m, cam.R_BC, 2.0, 1.0, 1,
                  reinterpret_cast<uint8_t*>(f.pixels.bytes.data()));
  return f;
}

// One 20 Hz period of vision.pad: `frame` written on its first tick, `n` on every tick, stamped
// with the tick (vision matches frames to the estimator's states by time).
void FeedPeriod(Graph* g, const io::CameraFrame& frame, const estimator::NavState& n, int64_t* tick) {
  io::CameraFrame fr = frame;
  fr.t_ns = *tick * 1'000'000;
  for (int k = 0; k < 50; ++k, ++*tick) {
    g->BeginTick(*tick);
    if (k == 0) g->WriteInput(0, &fr, *tick);
    estimator::NavState now = n;
    now.t_ns = *tick * 1'000'000;
    g->WriteInput(1, &now, *tick);
    g->Step(*tick);
  }
}

TEST(VisionModule, BadFramesAreRejectedAndCountedAndAGoodOneMeasures) {
  auto g = VisionGraph();
  const estimator::NavState nav = LevelOverThePad();
  const io::CameraFrame good = ViewFrom(nav);
  io::CameraFrame small = good;
  small.width = 640;  // a window that runs off the sensor
  small.x0 = 200;
  small.pixels.bytes.resize(640 * 480);
  io::CameraFrame truncated = good;
  truncated.pixels.bytes.resize(1000);
  estimator::NavState lost = nav;
  lost.status = 4;
  int64_t tick = 0;
  auto feed = [&](const io::CameraFrame& f, const estimator::NavState& n) { FeedPeriod(g.get(), f, n, &tick); };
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

// The pad estimate lives in the estimator's frame: when the estimate steps on purpose (a reset,
// reset_dp_W_m), the pad steps with it, and the next frame, placed with the new estimate,
// agrees with it instead of being refused as an outlier. A reset onto a pad fix (the estimate
// corrected against the held pad) leaves the pad where it is: stepping it would re-create the
// disagreement, reset after reset (campaign 4100000 run 32).
TEST(VisionModule, ThePadStepsWithAnEstimatorResetUnlessOntoIt) {
  for (const bool onto_pad : {false, true}) {
    SCOPED_TRACE(onto_pad ? "reset onto a pad fix" : "reset of the frame");
    auto g = VisionGraph();
    estimator::NavState nav = LevelOverThePad();
    const io::CameraFrame frame = ViewFrom(nav);
    int64_t tick = 0;
    for (int i = 0; i < 6; ++i) FeedPeriod(g.get(), frame, nav, &tick);
    const auto* pad = g->FindValue<PadEstimate>("vision.pad");
    ASSERT_TRUE(pad);
    const Eigen::Vector3d before = pad->p_WP_m;
    EXPECT_LT(before.head<2>().norm(), 0.02);
    const Eigen::Vector3d dp(-3.5, 3.8, 0.0);
    nav.reset_counter = 1;
    nav.reset_dp_W_m = dp;
    nav.reset_onto_pad = onto_pad;
    // A frame step: the same view, the estimate stepped with the frame. Onto the pad: the
    // estimate had been wrong and the view is where the tags said (the estimate's frame stays).
    if (!onto_pad) nav.p_WB_m += dp;
    const int32_t rejected = pad->rejected;
    for (int i = 0; i < 4; ++i) FeedPeriod(g.get(), frame, nav, &tick);
    const Eigen::Vector3d want = onto_pad ? before : Eigen::Vector3d(before + dp);
    EXPECT_LT((pad->p_WP_m - want).norm(), 0.02) << pad->p_WP_m.transpose();
    EXPECT_EQ(pad->rejected, rejected);
    EXPECT_TRUE(pad->valid);
  }
}

// A precision landing (nav.precision_landing, GPS aiding): the pad is held where GPS put it and
// each sighting fixes the vehicle against it, so a step of the estimate (GPS's white error) does
// not move the landing point; without the flag the pad follows the estimate.
TEST(VisionModule, APrecisionLandingHoldsThePadAndFixesTheVehicle) {
  for (const bool landing : {false, true}) {
    SCOPED_TRACE(landing ? "precision landing" : "GPS-frame landing");
    auto g = VisionGraph();
    estimator::NavState nav = LevelOverThePad();
    nav.gps_aiding = true;
    const io::CameraFrame frame = ViewFrom(nav);
    int64_t tick = 0;
    auto feed = [&](const estimator::NavState& n) { FeedPeriod(g.get(), frame, n, &tick); };
    for (int i = 0; i < 6; ++i) feed(nav);
    const auto* pad = g->FindValue<PadEstimate>("vision.pad");
    const auto* fix = g->FindValue<estimator::PadFix>("vision.fix");
    ASSERT_TRUE(pad && fix);
    ASSERT_TRUE(pad->valid);
    const Eigen::Vector3d before = pad->p_WP_m;
    const Eigen::Vector3d p_true = nav.p_WB_m;
    nav.precision_landing = landing;
    nav.p_WB_m += Eigen::Vector3d(0.04, -0.03, 0.0);  // the estimate steps; the vehicle and its view do not
    for (int i = 0; i < 6; ++i) feed(nav);
    const double moved = (pad->p_WP_m - before).norm();
    if (landing) {
      EXPECT_LT(moved, 1e-9);
      EXPECT_TRUE(pad->valid);
      EXPECT_LT((fix->p_WB_m - p_true).norm(), 0.01) << fix->p_WB_m.transpose();  // where the vehicle is
      EXPECT_LT(fix->sigma_m.maxCoeff(), 0.05);
    } else {
      EXPECT_GT(moved, 0.03);  // the pad followed the estimate's step
      EXPECT_EQ(fix->t_ns, 0);  // no fixes while GPS aids
    }
  }
}

// Tracking through a readout window: after a full frame with the bundle, vision asks for a
// window around it (containing every tag corner of the next frame, smaller than the sensor),
// measures from the windowed frame, and asks for the full frame again once a window shows no tag.
TEST(VisionModule, TracksThroughAReadoutWindowAndFallsBackToTheFullFrame) {
  auto g = VisionGraph();
  estimator::NavState nav;
  nav.status = 2;
  nav.p_WB_m = Eigen::Vector3d(0.05, 0.6, 2.0);
  nav.v_W_mps = Eigen::Vector3d(0.0, 0.0, -0.4);  // descending
  sim::CameraModel cam;
  sim::PadScene scene;
  sim::GroundRenderer renderer(cam, scene, 3);
  int64_t tick = 0;
  uint64_t frame_index = 0;
  // Renders the true view through a window (full frame if w = 0) and runs one 20 Hz period.
  auto feed = [&](sim::PixelWindow w) {
    if (w.w == 0) w = sim::FullWindow(cam);
    io::CameraFrame fr;
    fr.t_ns = tick * 1'000'000;
    fr.x0 = static_cast<uint32_t>(w.x0);
    fr.y0 = static_cast<uint32_t>(w.y0);
    fr.width = static_cast<uint32_t>(w.w);
    fr.height = static_cast<uint32_t>(w.h);
    fr.pixels.bytes.resize(static_cast<size_t>(w.w) * w.h);
    renderer.Render(nav.p_WB_m + cam.p_BC_m, cam.R_BC, 2.0, 1.0, ++frame_index, w,
                    reinterpret_cast<uint8_t*>(fr.pixels.bytes.data()));
    for (int k = 0; k < 50; ++k, ++tick) {
      g->BeginTick(tick);
      if (k == 0) g->WriteInput(0, &fr, tick);
      nav.t_ns = tick * 1'000'000;
      g->WriteInput(1, &nav, tick);
      g->Step(tick);
      if (k == 0) nav.p_WB_m += nav.v_W_mps * 0.05;  // the vehicle moves before the next frame
    }
  };
  const auto* pad = g->FindValue<PadEstimate>("vision.pad");
  const auto* win = g->FindValue<io::CameraWindow>("vision.window");
  ASSERT_TRUE(pad && win);
  feed({});
  ASSERT_EQ(pad->accepted, 1);
  ASSERT_GT(win->width, 0u);
  const sim::PixelWindow w{static_cast<int32_t>(win->x0), static_cast<int32_t>(win->y0),
                           static_cast<int32_t>(win->width), static_cast<int32_t>(win->height)};
  EXPECT_LT(w.w * w.h, cam.width * cam.height / 2);
  // Every tag corner of the next frame's true view falls inside the window.
  const Eigen::Vector3d p_WC = nav.p_WB_m + cam.p_BC_m;
  for (const sim::TagPlacement& t : scene.tags) {
    for (const Eigen::Vector3d& c : sim::TagCornersW(scene, t)) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(sim::ProjectPoint(cam, cam.R_BC.transpose() * (c - p_WC), &uv));
      EXPECT_GE(uv.x(), w.x0);
      EXPECT_LT(uv.x(), w.x0 + w.w);
      EXPECT_GE(uv.y(), w.y0);
      EXPECT_LT(uv.y(), w.y0 + w.h);
    }
  }
  feed(w);
  EXPECT_EQ(pad->accepted, 2);
  EXPECT_GE(pad->tags_seen, 3);
  EXPECT_LT(pad->p_WP_m.head<2>().norm(), 0.02);
  EXPECT_GT(win->width, 0u);
  feed({0, 0, 64, 64});  // a window on bare ground: nothing seen
  EXPECT_EQ(pad->tags_seen, 0);
  EXPECT_EQ(win->width, 0u);  // next: the full frame
  EXPECT_EQ(win->height, 0u);
  feed({});
  EXPECT_EQ(pad->accepted, 3);
}

}  // namespace
}  // namespace roost::vision
