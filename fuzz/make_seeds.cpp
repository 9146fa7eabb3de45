// Writes the seed corpus of every harness (fuzz/corpus/<harness>/) from the builders the
// tests use: requests of every RPC, frames with clouds, panoramas and masks, snapshots, a
// frame log, a saved robot state; text seeds are the repository's own files.
//   build/bin/pose_fuzz_seeds SOURCE_DIR OUT_DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pose/map/map_snapshot.hpp"
#include "pose/record/mcap_writer.hpp"
#include "rpc_dispatch.hpp"
#include "server/frame_log.hpp"
#include "server/planning_session.hpp"
#include "server/session_settings.hpp"
#include "wire/wire.hpp"

namespace fs = std::filesystem;
using namespace pose;

namespace {

fs::path g_out;

void write(const std::string& harness, const std::string& name, const std::string& bytes) {
  fs::create_directories(g_out / harness);
  std::ofstream(g_out / harness / name, std::ios::binary | std::ios::trunc) << bytes;
}

void copyFiles(const fs::path& from, const std::string& ext, const std::string& harness) {
  for (const auto& e : fs::directory_iterator(from)) {
    if (e.path().extension() != ext) continue;
    std::ifstream in(e.path(), std::ios::binary);
    write(harness, e.path().filename().string(),
          std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()));
  }
}

v1::SensorFrame wallFrame(double t_s, double y) {
  std::vector<Vector3f> pts;
  for (int j = 0; j < 40; ++j)
    for (int k = 0; k < 20; ++k) pts.emplace_back(5.05f, 3.05f + 0.1f * static_cast<float>(j), 0.25f + 0.1f * static_cast<float>(k));
  v1::SensorFrame f;
  f.set_session_id("s");
  f.set_mission_time_s(t_s);
  wire::encodePoints(pts, Vector3d(1, y, 1), f.mutable_cloud());
  *f.mutable_body_pose() = wire::toWire(Isometry3d(Eigen::Translation3d(1, y, 0)));
  return f;
}

/// A frame with a 64 x 32 panorama and a mask over its middle (class "machine").
v1::SensorFrame cameraFrame() {
  v1::SensorFrame f = wallFrame(1.0, 5.0);
  cv::Mat rgb(32, 64, CV_8UC3, cv::Scalar(40, 80, 120));
  wire::encodePng(rgb, f.add_images());
  f.mutable_images(0)->set_camera_model("equirectangular");
  wire::setCameraPose(Isometry3d(Eigen::Translation3d(1, 5, 1)), f.mutable_images(0));
  cv::Mat ids(32, 64, CV_32SC1, cv::Scalar(0));
  ids(cv::Rect(24, 10, 16, 12)).setTo(1);
  robot::MaskInfo m;
  m.mask_id = 1;
  m.class_id = 1;
  m.score = 0.9f;
  wire::encodeMasks(ids, {m}, {"background", "machine", "shelf"}, f.add_masks());
  return f;
}

/// The harness's session request, with a parameter override so the seed covers that field.
v1::OpenSessionRequest openRequest(const std::string& robot) {
  v1::OpenSessionRequest r = fuzz::sessionRequest(robot);
  r.set_parameters_yaml("map:\n  ray_range_m: 6.0\n");
  return r;
}

void rpc(int index, const std::string& name, const google::protobuf::Message& m) {
  write("rpc_requests", name, std::string(1, static_cast<char>(index)) + m.SerializeAsString());
}

void rpcSeeds(const std::string& snapshot) {
  rpc(0, "open_session", openRequest("seed-robot"));
  v1::CloseSessionRequest close;
  close.set_session_id("s");
  rpc(1, "close_session", close);
  rpc(2, "list_sessions", v1::ListSessionsRequest{});
  rpc(3, "frame", wallFrame(0.5, 4.0));
  rpc(3, "frame_camera", cameraFrame());
  v1::GetTourRequest tour;
  tour.set_session_id("s");
  rpc(4, "get_tour", tour);
  rpc(5, "watch_tour", tour);
  v1::ArrivalReport arrival;
  arrival.set_session_id("s");
  arrival.set_object_id(1);
  arrival.set_sector(2);
  *arrival.mutable_body_pose() = wire::toWire(Isometry3d(Eigen::Translation3d(2, 5, 0)));
  rpc(6, "arrival", arrival);
  v1::ExportMapRequest exp;
  exp.set_session_id("s");
  exp.set_include_snapshot(true);
  exp.set_include_ply(true);
  rpc(7, "export_map", exp);
  v1::NextCommandRequest next;
  next.set_session_id("s");
  next.set_mission_time_s(1.0);
  next.set_frames_sent(1);
  next.mutable_state()->set_x(1.0);
  next.mutable_state()->set_y(5.0);
  rpc(8, "next_command", next);
  v1::GetReportRequest report;
  report.set_session_id("s");
  rpc(9, "get_report", report);
  v1::CastRaysRequest rays;
  rays.mutable_map()->set_session_id("s");
  rays.set_rays(wire::encodeRays(std::vector<wire::Ray>{{Vector3d(1, 5, 1), Vector3d(1, 0, 0)},
                                                        {Vector3d(1, 5, 1), Vector3d(0, 1, 0.2)}}));
  rays.set_max_range_m(8.0);
  rpc(10, "cast_rays_session", rays);
  rays.mutable_map()->set_snapshot(snapshot);
  rays.set_stop_at_unknown(true);
  rpc(10, "cast_rays_snapshot", rays);
  v1::PostureGridRequest grid;
  grid.mutable_map()->set_session_id("s");
  v1::PostureQuery* q = grid.add_queries();
  *q->mutable_sensor() = wire::toWire(Vector3d(3, 5, 0.7));
  *q->mutable_object_box() = wire::toWire(AlignedBox3d(Vector3d(5.5, 4, 0), Vector3d(6.5, 6, 2.5)));
  grid.mutable_options()->add_pitches_deg(-15);
  grid.mutable_options()->add_pitches_deg(0);
  grid.mutable_options()->add_rolls_deg(0);
  grid.mutable_options()->set_range_m(4.0);
  rpc(11, "posture_grid", grid);
  v1::SolveTspRequest tsp;
  const std::vector<Eigen::Vector2d> p = {{0, 0}, {3, 0}, {3, 4}, {0, 4}, {1.5, 2}, {5, 5}, {6, 1}};
  tsp.set_n(static_cast<uint32_t>(p.size()));
  for (const auto& a : p)
    for (const auto& b : p) tsp.add_costs((a - b).norm());
  tsp.set_ends(v1::SolveTspRequest::OPEN_BETWEEN);
  tsp.set_start(0);
  tsp.set_end(5);
  tsp.set_max_iterations(10);
  rpc(12, "solve_tsp", tsp);
  v1::SolveTspRequest large;  // past Held-Karp's 12 nodes: the heuristic search
  large.set_n(15);
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j) large.add_costs(i == j ? 0.0 : 1.0 + (i * 7 + j * 3) % 11);
  large.set_max_iterations(20);
  rpc(12, "solve_tsp_large", large);
}

void imageSeeds() {
  auto header = [](uint8_t kind, int w, int h) {
    std::string s(5, '\0');
    s[0] = static_cast<char>(kind);
    s[1] = static_cast<char>(w & 0xff);
    s[2] = static_cast<char>(w >> 8);
    s[3] = static_cast<char>(h & 0xff);
    s[4] = static_cast<char>(h >> 8);
    return s;
  };
  std::vector<uchar> buf;
  cv::Mat rgb(12, 16, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::imencode(".png", rgb, buf);
  write("wire_image", "colour.png", header(0, 16, 12) + std::string(buf.begin(), buf.end()));
  cv::imencode(".jpg", rgb, buf);
  write("wire_image", "colour.jpg", header(1, 16, 12) + std::string(buf.begin(), buf.end()));
  cv::Mat ids(12, 16, CV_16UC1, cv::Scalar(0));
  ids(cv::Rect(4, 3, 6, 5)).setTo(7);
  cv::imencode(".png", ids, buf);
  write("wire_image", "mask.png", header(2 | (7 << 2), 16, 12) + std::string(buf.begin(), buf.end()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: pose_fuzz_seeds SOURCE_DIR OUT_DIR\n");
    return 2;
  }
  const fs::path src = argv[1];
  g_out = argv[2];
  // A session with the wall and the camera frame mapped: its map and object models.
  service::PlanningSession session("seed", service::settingsFromRequest(openRequest("seed")));
  session.mapFrame(wire::decodeFrame(wallFrame(0.0, 5.0), session.frameFormat()));
  session.mapFrame(wire::decodeFrame(cameraFrame(), session.frameFormat()));
  const service::SnapshotBytes full = session.takeSnapshot();
  // Small maps for the snapshot seeds (a few blocks: short inputs fuzz faster).
  service::PlanningSession tiny("tiny", service::settingsFromRequest(openRequest("tiny")));
  v1::SensorFrame close;
  std::vector<Vector3f> few = {{1.55f, 5.0f, 1.0f}, {1.55f, 5.1f, 1.0f}, {1.55f, 5.0f, 1.1f}};
  wire::encodePoints(few, Vector3d(1.2, 5.05, 1.05), close.mutable_cloud());
  tiny.mapFrame(wire::decodeFrame(close, tiny.frameFormat()));
  service::SnapshotBytes snap = tiny.takeSnapshot();
  snap.objects = full.objects;
  write("map_snapshot", "tiny.posemap", snap.map);
  write("map_snapshot", "empty.posemap", map::encodeSnapshot(map::OccupancyMap{}));
  if (snap.objects) write("object_snapshot", "camera.poseobj", *snap.objects);

  rpcSeeds(snap.map);
  write("wire_frame", "wall", wallFrame(0.0, 5.0).SerializeAsString());
  write("wire_frame", "camera", cameraFrame().SerializeAsString());
  v1::SensorFrame sensor = wallFrame(0.0, 5.0);
  sensor.mutable_cloud()->set_points_in_sensor_frame(true);
  sensor.mutable_cloud()->mutable_fields(0)->set_type(v1::PointField::FLOAT64);  // a layout the decoder must refuse
  write("wire_frame", "float64_x_in_float32_records", sensor.SerializeAsString());
  imageSeeds();

  // A frame log of three frames, and the saved state of a robot.
  const fs::path tmp = fs::temp_directory_path() / "pose_fuzz_seeds";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  {
    service::FrameLogWriter w(tmp, 1);
    for (int k = 0; k < 3; ++k) w.append(static_cast<uint64_t>(k + 1), wallFrame(k, 4.0 + k).SerializeAsString());
  }
  std::ifstream log(tmp / service::frameLogName(1), std::ios::binary);
  const std::string log_bytes((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  write("frame_log", "three_frames.wal", log_bytes);
  write("frame_log", "torn.wal", log_bytes.substr(0, log_bytes.size() - 7));
  fs::remove_all(tmp);
  write("robot_store", "manifest",
        std::string(R"({"format": 2, "robot_name": "r", "frames": 3, "map_file": "map-00000000000000000003.posemap"})") +
            std::string(1, '\0') + snap.map);
  write("robot_store", "legacy", std::string(R"({"frames": 2})") + std::string(1, '\0') + snap.map);

  // Recordings: two channels (one with a schema) over several small chunks, and one chunk.
  for (const size_t chunk_bytes : {size_t{64}, size_t{1} << 20}) {
    const fs::path mcap = tmp.parent_path() / "pose_fuzz_seed.mcap";
    {
      record::McapWriter w(mcap, {chunk_bytes, "", "pose_fuzz_seeds"});
      const uint16_t schema = w.addSchema("pose.Pose", "jsonschema", R"({"type": "object"})");
      const uint16_t pose_ch = w.addChannel(schema, "/pose", "json", {{"frame", "map"}});
      const uint16_t log_ch = w.addChannel(0, "/events", "json");
      for (uint64_t k = 0; k < 4; ++k) {
        w.write(pose_ch, k * 1000000000ull, R"({"x": )" + std::to_string(k) + "}");
        if (k % 2 == 1) w.write(log_ch, k * 1000000000ull + 5, R"({"text": "plan"})");
      }
      w.close();
    }
    std::ifstream in(mcap, std::ios::binary);
    write("mcap", chunk_bytes < 1024 ? "small_chunks.mcap" : "one_chunk.mcap",
          std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()));
    fs::remove(mcap);
  }

  // Text seeds: the repository's own files and the tests' inputs.
  copyFiles(src / "scenes", ".yaml", "scene_yaml");
  copyFiles(src / "scenes" / "tours", ".yaml", "tour_file");
  copyFiles(src / "engine" / "profiles", ".yaml", "parameters");
  write("parameters", "override.yaml", "map:\n  resolution_m: 0.2\nposture:\n  pitches_deg: [-20, 0, 20]\n");
  write("tsplib", "euc2d.tsp",
        "NAME : tiny\nTYPE:TSP\nDIMENSION :3\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 3.0 4.4\n3 0.0 "
        "2.5e+00\nEOF\n");
  write("tsplib", "explicit.atsp",
        "NAME: f\nTYPE: ATSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
        "EDGE_WEIGHT_SECTION\n0 1 2\n3 0 4\n5 6\n0\nEOF\n");
  write("tsplib", "att.tsp", "NAME: a\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: ATT\nNODE_COORD_SECTION\n1 0 0\n2 10 0\nEOF\n");
  write("vlm_reply", "verdict.json", R"({"keep": [3, 7], "confidence": 0.76, "reason": "top left", "done": false})");
  write("vlm_reply", "fenced.md", "```json\n{\"keep\": [], \"confidence\": 1, \"reason\": \"x\", \"done\": true}\n```");
  write("vlm_reply", "heartbeat.json", R"({"status": "ok", "reason": "still unseen faces"})");
  write("vlm_reply", "arrival.json", R"({"postures": [{"pitch_deg": -15, "roll_deg": 0}], "confidence": 0.8, "reason": "top"})");
  std::printf("seeds written to %s\n", g_out.c_str());
  return 0;
}
