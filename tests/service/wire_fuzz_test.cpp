// Random and mutated frames never crash the decoders: each is either accepted or refused
// with InvalidArgument (what the server turns into INVALID_ARGUMENT / a rejected frame).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "pose/core/error.hpp"
#include "service/test_server.hpp"

namespace pose::test {
namespace {

TEST(WireFuzz, RandomPointCloudLayoutsAreAcceptedOrRefusedNeverCrash) {
  std::mt19937_64 rng(12345);
  auto pick = [&](uint64_t n) { return std::uniform_int_distribution<uint64_t>(0, n - 1)(rng); };
  size_t accepted = 0, refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    v1::PointCloud c;
    const int fields = static_cast<int>(pick(5));
    const char* names[] = {"x", "y", "z", "intensity", "x"};
    for (int f = 0; f < fields; ++f) {
      v1::PointField* pf = c.add_fields();
      pf->set_name(names[pick(5)]);
      pf->set_offset(static_cast<uint32_t>(pick(40)));
      pf->set_type(static_cast<v1::PointField::Type>(pick(10)));  // includes invalid enum values
      pf->set_count(static_cast<uint32_t>(pick(3)));
    }
    c.set_point_step(static_cast<uint32_t>(pick(48)));
    c.set_point_count(pick(4) == 0 ? (uint64_t{1} << 62) : pick(20));
    std::string data(pick(600), '\0');
    for (char& b : data) b = static_cast<char>(pick(256));
    c.set_data(data);
    c.set_points_in_sensor_frame(pick(2) == 0);
    c.mutable_sensor_pose()->mutable_orientation()->set_w(pick(2) == 0 ? 1.0 : 0.5);
    try {
      (void)wire::decodePoints(c, "cloud");
      ++accepted;
    } catch (const InvalidArgument&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0u);
  EXPECT_EQ(accepted + refused, 3000u);
}

TEST(WireFuzz, MutatedFramesDecodeOrAreRefusedBySession) {
  // A real frame with a panorama and masks, then random byte flips of its serialisation:
  // whatever still parses as a SensorFrame is decoded by a session (accepted or refused).
  TestServer ts;
  client::RobotClient c(ts.clientOptions());
  v1::OpenSessionRequest open = openRequest("fuzz");
  open.set_occupancy_only(false);
  open.set_panorama_width(64);
  open.set_panorama_height(32);
  c.open(open);
  v1::SensorFrame good = wallFrame();
  cv::Mat rgb(32, 64, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat ids(32, 64, CV_32SC1, cv::Scalar(0));
  ids(cv::Rect(10, 5, 20, 10)).setTo(3);
  wire::encodePng(rgb, good.add_images());
  wire::setCameraPose(Isometry3d::Identity(), good.mutable_images(0));
  wire::encodeMasks(ids, {{3, 1, 0.9f}}, {"background", "machine"}, good.add_masks());
  const std::string bytes = good.SerializeAsString();
  std::mt19937_64 rng(99);
  size_t parsed = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::string m = bytes;
    for (int k = 0; k < 8; ++k) m[rng() % m.size()] = static_cast<char>(rng() % 256);
    v1::SensorFrame f;
    if (!f.ParseFromString(m)) continue;
    ++parsed;
    f.clear_session_id();
    c.send(f);  // the server decodes it: accepted, or rejected with a reason
  }
  c.send(good);
  const v1::StreamSummary s = c.finishStream();
  EXPECT_EQ(s.frames_accepted() + s.frames_rejected(), parsed + 1);
  EXPECT_GE(s.frames_accepted(), 1u);
  // The server is still there.
  EXPECT_GT(c.exportMap(false, false, false).occupied_voxels(), 0u);
}

TEST(WireFuzz, AFloat64CoordinateBeyondFloatRangeIsRefused) {
  // Fuzz finding (wire_frame harness, fuzz/corpus/wire_frame/float64_x_in_float32_records):
  // a FLOAT64 x of 1e300 became an infinite float point that went on into the mapper.
  v1::PointCloud c;
  const char* names[] = {"x", "y", "z"};
  const v1::PointField::Type types[] = {v1::PointField::FLOAT64, v1::PointField::FLOAT32, v1::PointField::FLOAT32};
  const uint32_t offsets[] = {0, 8, 12};
  for (int k = 0; k < 3; ++k) {
    v1::PointField* f = c.add_fields();
    f->set_name(names[k]);
    f->set_offset(offsets[k]);
    f->set_type(types[k]);
    f->set_count(1);
  }
  c.set_point_step(16);
  c.set_point_count(2);
  std::string data(32, '\0');
  const double xs[] = {1.5, 1e300};
  const float yz[] = {2.0f, 3.0f};
  for (int i = 0; i < 2; ++i) {
    std::memcpy(data.data() + 16 * i, &xs[i], 8);
    std::memcpy(data.data() + 16 * i + 8, yz, 8);
  }
  c.set_data(data);
  try {
    (void)wire::decodePoints(c, "cloud");
    ADD_FAILURE() << "a point at x = 1e300 was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("cloud: point 1 lies beyond float range"), std::string::npos) << e.what();
  }
  c.set_point_count(1);  // the first point alone is fine
  c.set_data(data.substr(0, 16));
  const std::vector<Vector3f> p = wire::decodePoints(c, "cloud");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], Vector3f(1.5f, 2.0f, 3.0f));
}

}  // namespace
}  // namespace pose::test
