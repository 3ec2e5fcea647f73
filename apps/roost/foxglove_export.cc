#include "apps/roost/foxglove_export.h"

#include <google/protobuf/message.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <memory>

#include "logs/foxglove_schemas.h"
#include "logs/log_file.h"
#include "logs/mcap.h"
#include "modules/estimator/msgs.h"
#include "modules/io/msgs.h"
#include "modules/math/core/rotation.h"
#include "modules/sim/msgs.h"
#include "modules/trajectory/msgs.h"
#include "modules/vision/msgs.h"
#include "runtime/config_error.h"
#include "runtime/wire.h"

namespace roost::app {

namespace pb = google::protobuf;
namespace fox = logs::fox;

namespace {

constexpr double kPadSide_m = 0.9;  // the charging pad's square (facts.md); drawn, not used to fly

struct Writer {
  logs::McapWriter mcap;
  logs::FoxgloveSchemas schemas;
  std::map<std::string, uint16_t> schema_ids;
  std::map<std::string, uint16_t> channels;
  std::map<std::string, uint32_t> seq;
  FoxgloveExportResult result;
  std::string buf;

  uint16_t Channel(const std::string& topic, const std::string& type) {
    auto it = channels.find(topic);
    if (it != channels.end()) return it->second;
    auto s = schema_ids.find(type);
    if (s == schema_ids.end())
      s = schema_ids.emplace(type, mcap.AddSchema(type, "protobuf", schemas.file_descriptor_set()))
              .first;
    return channels[topic] =
               mcap.AddChannel(s->second, topic, "protobuf", {{"roost.view", "foxglove"}});
  }
  void Write(const std::string& topic, const pb::Message& m, int64_t tick) {
    const uint16_t ch = Channel(topic, m.GetDescriptor()->full_name());
    buf.clear();
    m.SerializeToString(&buf);
    const uint64_t t = static_cast<uint64_t>(tick) * 1'000'000;
    mcap.WriteMessage(ch, seq[topic]++, t, t, buf.data(), buf.size());
    ++result.messages[topic];
  }
  std::unique_ptr<pb::Message> New(const char* type) { return schemas.New(type); }
};

void Transform(pb::Message* tfs, int64_t t_ns, const char* parent, const char* child,
               const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  pb::Message* t = fox::Add(tfs, "transforms");
  fox::SetTime(t, "timestamp", t_ns);
  fox::Set(t, "parent_frame_id", std::string(parent));
  fox::Set(t, "child_frame_id", std::string(child));
  fox::SetVec3(t, "translation", p.x(), p.y(), p.z());
  fox::SetQuat(t, "rotation", q.x(), q.y(), q.z(), q.w());
}

void PoseView(Writer* w, const char* topic, int64_t tick, int64_t t_ns, const Eigen::Vector3d& p,
              const Eigen::Quaterniond& q) {
  auto m = w->New("foxglove.PoseInFrame");
  fox::SetTime(m.get(), "timestamp", t_ns);
  fox::Set(m.get(), "frame_id", std::string("world"));
  const double pp[3] = {p.x(), p.y(), p.z()}, qq[4] = {q.x(), q.y(), q.z(), q.w()};
  fox::SetPose(m.get(), "pose", pp, qq);
  w->Write(topic, *m, tick);
}

// The camera's mounting, as the stack was configured in this log (vision parameters).
void CameraExtrinsics(const logs::LogMeta& meta, Eigen::Vector3d* p_BC, Eigen::Quaterniond* q_BC) {
  *p_BC = Eigen::Vector3d(0, 0, -0.06);
  Eigen::Vector3d rpy(M_PI, 0.0, -M_PI / 2);
  try {
    const YAML::Node v = YAML::Load(meta.stack_params_yaml)["vision"];
    if (v && v["p_BC_m"])
      for (int i = 0; i < 3; ++i) (*p_BC)[i] = v["p_BC_m"][i].as<double>();
    if (v && v["rpy_BC_rad"])
      for (int i = 0; i < 3; ++i) rpy[i] = v["rpy_BC_rad"][i].as<double>();
  } catch (const YAML::Exception&) {
    // Older logs without vision parameters: the defaults above.
  }
  *q_BC = dmath::QuatRpy(rpy);  // z-y-x, as the vision module composes it
}

template <class T>
bool DecodeAs(const logs::LogFile& f, const logs::LogMessage& m, T* out) {
  return wire::Decode(f.data(m), out);
}

void ExportFile(Writer* w, const std::string& path) {
  logs::LogFile f;
  std::string err;
  if (!f.Open(path, &err)) throw ConfigError(err);
  const uint16_t camera = f.FindChannel("input", "camera");
  const uint16_t gps = f.FindChannel("input", "gps");
  const uint16_t nav = f.FindChannel("output", "estimator.nav");
  const uint16_t pad = f.FindChannel("output", "vision.pad");
  const uint16_t setpoint = f.FindChannel("output", "trajectory.setpoint");
  const uint16_t truth = f.FindChannel("truth", "truth");
  Eigen::Vector3d p_BC;
  Eigen::Quaterniond q_BC;
  CameraExtrinsics(f.meta(), &p_BC, &q_BC);

  // The planned path of this file (a sortie, as logs rotate on the pad): one entity at its start.
  if (setpoint != 0 && !f.messages().empty()) {
    auto up = w->New("foxglove.SceneUpdate");
    pb::Message* e = fox::Add(up.get(), "entities");
    const int64_t tick0 = f.messages().front().tick;
    fox::SetTime(e, "timestamp", tick0 * 1'000'000);
    fox::Set(e, "frame_id", std::string("world"));
    fox::Set(e, "id", std::string("planned_path"));
    pb::Message* line = fox::Add(e, "lines");
    fox::SetEnum(line, "type", 0);  // LINE_STRIP
    const double origin[3] = {0, 0, 0}, ident[4] = {0, 0, 0, 1};
    fox::SetPose(line, "pose", origin, ident);
    fox::Set(line, "thickness", 0.05);
    fox::SetColor(line, "color", 0.1, 0.6, 1.0, 1.0);
    Eigen::Vector3d last(1e9, 0, 0);
    int points = 0;
    for (const auto& m : f.messages()) {
      if (m.channel_id != setpoint) continue;
      trajectory::TrajectorySetpoint s;
      if (!DecodeAs(f, m, &s) || !s.valid || (s.p_W_m - last).norm() < 0.1) continue;
      last = s.p_W_m;
      pb::Message* pt = fox::Add(line, "points");
      fox::Set(pt, "x", s.p_W_m.x());
      fox::Set(pt, "y", s.p_W_m.y());
      fox::Set(pt, "z", s.p_W_m.z());
      ++points;
    }
    if (points > 1) w->Write("/scene", *up, tick0);
  }

  int64_t last_pad_tick = -1'000'000;
  for (const auto& m : f.messages()) {
    if (m.channel_id == camera) {
      io::CameraFrame fr;
      if (!DecodeAs(f, m, &fr) || fr.width == 0 || fr.height == 0) continue;
      auto img = w->New("foxglove.RawImage");
      fox::SetTime(img.get(), "timestamp", fr.t_ns);
      fox::Set(img.get(), "frame_id", std::string("camera"));
      fox::SetU32(img.get(), "width", fr.width);
      fox::SetU32(img.get(), "height", fr.height);
      fox::Set(img.get(), "encoding", std::string("mono8"));
      fox::SetU32(img.get(), "step", fr.width);
      fox::Set(img.get(), "data", fr.pixels.bytes);
      w->Write("/camera/image", *img, m.tick);
    } else if (m.channel_id == gps) {
      io::GpsFix g;
      if (!DecodeAs(f, m, &g) || g.fix_type < 2) continue;
      auto fix = w->New("foxglove.LocationFix");
      fox::SetTime(fix.get(), "timestamp", g.fix_t_ns);
      fox::Set(fix.get(), "frame_id", std::string("gps"));
      fox::Set(fix.get(), "latitude", g.lat_e7 * 1e-7);
      fox::Set(fix.get(), "longitude", g.lon_e7 * 1e-7);
      fox::Set(fix.get(), "altitude", g.alt_mm * 1e-3);
      const double h = g.h_acc_mm * 1e-3, v = g.v_acc_mm * 1e-3;
      for (double c : {h * h, 0.0, 0.0, 0.0, h * h, 0.0, 0.0, 0.0, v * v})
        fox::AddDouble(fix.get(), "position_covariance", c);
      fox::SetEnum(fix.get(), "position_covariance_type",
                   1);  // APPROXIMATED: the receiver's own accuracy
      w->Write("/gps", *fix, m.tick);
    } else if (m.channel_id == nav) {
      estimator::NavState n;
      if (!DecodeAs(f, m, &n) || n.status < 2) continue;
      auto tfs = w->New("foxglove.FrameTransforms");
      Transform(tfs.get(), n.t_ns, "world", "body", n.p_WB_m, n.q_WB);
      Transform(tfs.get(), n.t_ns, "body", "camera", p_BC, q_BC);
      w->Write("/tf", *tfs, m.tick);
      PoseView(w, "/pose/estimate", m.tick, n.t_ns, n.p_WB_m, n.q_WB);
    } else if (m.channel_id == truth) {
      sim::Truth t;
      if (!DecodeAs(f, m, &t)) continue;
      auto tfs = w->New("foxglove.FrameTransforms");
      Transform(tfs.get(), t.t_ns, "world", "body_truth", t.p_WB_m, t.q_WB);
      w->Write("/tf", *tfs, m.tick);
      PoseView(w, "/pose/truth", m.tick, t.t_ns, t.p_WB_m, t.q_WB);
    } else if (m.channel_id == pad) {
      vision::PadEstimate p;
      if (!DecodeAs(f, m, &p) || !p.initialised) continue;
      const Eigen::Quaterniond q_WP(Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()));
      auto tfs = w->New("foxglove.FrameTransforms");
      Transform(tfs.get(), p.t_ns, "world", "pad", p.p_WP_m, q_WP);
      w->Write("/tf", *tfs, m.tick);
      if (m.tick - last_pad_tick < 1000) continue;
      last_pad_tick = m.tick;
      auto up = w->New("foxglove.SceneUpdate");
      pb::Message* e = fox::Add(up.get(), "entities");
      fox::SetTime(e, "timestamp", p.t_ns);
      fox::Set(e, "frame_id", std::string("pad"));
      fox::Set(e, "id", std::string("pad"));
      fox::SetBool(e, "frame_locked", true);
      pb::Message* cube = fox::Add(e, "cubes");
      const double c[3] = {0, 0, -0.01}, ident[4] = {0, 0, 0, 1};
      fox::SetPose(cube, "pose", c, ident);
      fox::SetVec3(cube, "size", kPadSide_m, kPadSide_m, 0.02);
      if (p.valid)
        fox::SetColor(cube, "color", 0.2, 0.8, 0.2, 0.8);
      else
        fox::SetColor(cube, "color", 0.9, 0.6, 0.1, 0.8);
      w->Write("/scene", *up, m.tick);
    }
  }
}

}  // namespace

FoxgloveExportResult ExportFoxglove(const std::vector<std::string>& log_files,
                                    const std::string& out_path) {
  logs::McapWriterOptions o;
  o.profile = "";  // a plain MCAP of well-known schemas
  Writer w{logs::McapWriter(o), {}, {}, {}, {}, {}, {}};
  std::string err;
  if (!w.mcap.Open(out_path, &err)) throw ConfigError(out_path + ": " + err);
  for (size_t i = 0; i < log_files.size(); ++i) {
    std::fprintf(stderr, "export: %s (%zu of %zu)\n", log_files[i].c_str(), i + 1,
                 log_files.size());
    ExportFile(&w, log_files[i]);
  }
  if (!w.mcap.Close(&err)) throw ConfigError(out_path + ": " + err);
  w.result.bytes = w.mcap.bytes_written();
  return w.result;
}

}  // namespace roost::app
