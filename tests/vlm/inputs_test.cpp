// Session inputs (tint, prompt, tokens, hashing) and the offline provider's rules.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pose/vlm/inputs.hpp"
#include "pose/vlm/providers.hpp"
#include "pose/vlm/verdict.hpp"

namespace pose::vlm {
namespace {

TEST(Tint, HalfTheMaskMappedIsHalfTinted) {
  // Camera at the origin looking along +x; a 1 × 1 m patch at x = 3 is the object's mask,
  // and only its right half (y < 0) is mapped.
  const sensors::Panorama pano(1024, 512);
  map::OccupancyMap map;  // empty: nothing occludes
  std::vector<map::VoxelKey> voxels;
  for (double y = -0.45; y < 0.0; y += 0.1) {
    for (double z = -0.45; z < 0.5; z += 0.1) voxels.push_back(map.keyOf(Vector3d(3.05, y, z)));
  }
  auto px = [&](double y, double z) { return pano.project(Vector3d(3.0, y, z)); };
  const Eigen::Vector2d a = px(0.5, 0.5), b = px(-0.5, -0.5);  // left-top, right-bottom
  semantic::KeyFrame kf;
  kf.roi = cv::Rect(cv::Point(static_cast<int>(a.x()), static_cast<int>(a.y())),
                    cv::Point(static_cast<int>(b.x()), static_cast<int>(b.y())));
  kf.crop = cv::Mat(kf.roi.size(), CV_8UC3, cv::Scalar(100, 100, 100));
  kf.mask = cv::Mat(kf.roi.size(), CV_8UC1, cv::Scalar(255));
  kf.mask_pixels = kf.roi.area();
  InputOptions o;
  const SectorImage im = tintKeyFrame(map, voxels, kf, 2, pano, o);
  EXPECT_EQ(im.sector, 2);
  EXPECT_EQ(im.mask_pixels, kf.roi.area());
  EXPECT_NEAR(im.tintFraction(), 0.5, 0.12);
  EXPECT_EQ(std::max(im.image.cols, im.image.rows), o.sector_image_px);
  // An occupied wall between camera and patch (voxel column x = 1.5 .. 1.6 m) hides it.
  for (int ky = -7; ky <= 7; ++ky) {
    for (int kz = -7; kz <= 7; ++kz) {
      for (int k = 0; k < 6; ++k) map.update(map::VoxelKey(15, ky, kz), true);
    }
  }
  EXPECT_EQ(tintKeyFrame(map, voxels, kf, 2, pano, o).tinted_pixels, 0);
}

TEST(Images, EncodedImagesDecodeToTheirSize) {
  const cv::Mat img(37, 53, CV_8UC3, cv::Scalar(1, 2, 3));
  const Image im = encodeImage("x", img);
  EXPECT_EQ(im.width, 53);
  EXPECT_EQ(im.height, 37);
  const cv::Mat back = cv::imdecode(im.png, cv::IMREAD_COLOR);
  EXPECT_EQ(back.cols, 53);
  EXPECT_EQ(back.rows, 37);
}

TEST(Tokens, EstimateFollowsTheDocumentedFormula) {
  EXPECT_EQ(estimateTextTokens("abcd"), 1);
  EXPECT_EQ(estimateTextTokens("abcde"), 2);
  EXPECT_EQ(estimateImageTokens(256, 256), 85 + 170);          // one tile
  EXPECT_EQ(estimateImageTokens(1024, 512), 85 + 170 * 2);     // 2 x 1 tiles
  EXPECT_EQ(estimateImageTokens(4096, 2048), 85 + 170 * 6);    // -> 2048 x 1024 -> 1536 x 768
  Request r;
  r.text = std::string(400, 'a');
  r.images.push_back({"m", {}, 256, 256});
  const Usage u = estimateUsage(r, std::string(40, 'b'));
  EXPECT_EQ(u.prompt_tokens, 100 + 255);
  EXPECT_EQ(u.completion_tokens, 10);
  EXPECT_TRUE(u.estimated);
}

TEST(Hash, StableAndIgnoresTheStructuredFacts) {
  Request a;
  a.model = "m";
  a.text = "t";
  Request b = a;
  b.facts.voxels = 99;
  EXPECT_EQ(a.hash(), b.hash());
  EXPECT_EQ(a.hash().size(), 16u);
  b.text = "u";
  EXPECT_NE(a.hash(), b.hash());
  EXPECT_EQ(base64Encode({'M', 'a', 'n'}), "TWFu");
  EXPECT_EQ(base64Encode({'M', 'a'}), "TWE=");
  EXPECT_EQ(base64Encode({'M'}), "TQ==");
}

/// Facts of an object seen from sectors 0 and 1 only, candidates in every sector.
ConsultFacts factsSeenFrom(std::vector<int> seen, double tint) {
  ConsultFacts f;
  f.object_id = 4;
  f.class_name = "forklift";
  f.voxels = 500;
  f.mapped_top_z = 2.0;
  f.visible_top_z = 2.1;
  f.sensor_height_m = 0.7;
  f.half_fov_rad = 22.5 * kDegToRad;
  f.pitches_rad = {-30 * kDegToRad, 0.0, 30 * kDegToRad};
  f.tint_fraction = tint;
  for (int s = 0; s < 8; ++s) {
    SectorFacts sf;
    sf.sector = s;
    sf.seen = std::find(seen.begin(), seen.end(), s) != seen.end();
    sf.tint_fraction = sf.seen ? tint : -1.0;
    f.sectors.push_back(sf);
    planning::CandidateRow row;
    row.id = s + 1;
    row.sector = s;
    row.standoff_m = 3.0;
    row.score_px2 = 5000.0 + 100.0 * s;
    row.tilted_score_px2 = row.score_px2;
    f.table.push_back(row);
  }
  return f;
}

Verdict offlineVerdict(const ConsultFacts& f) {
  Request r;
  r.kind = CallKind::kConsult;
  r.facts = f;
  const Reply reply = OfflineProvider().complete(r);
  EXPECT_TRUE(reply.ok);
  EXPECT_TRUE(reply.usage.estimated);
  EXPECT_GT(reply.latency_s, 0.0);
  std::vector<int> ids;
  for (const auto& row : f.table) ids.push_back(row.id);
  std::string err;
  const auto v = parseVerdict(reply.content, ids, 3, &err);
  EXPECT_TRUE(v) << err << " in " << reply.content;
  return v.value_or(Verdict{});
}

TEST(OfflineRules, KeepUnseenSectorsNotNextToEachOther) {
  const Verdict v = offlineVerdict(factsSeenFrom({0, 1}, 0.9));
  ASSERT_EQ(v.keep.size(), 3u);
  std::vector<int> sectors;
  for (int id : v.keep) sectors.push_back(id - 1);
  for (size_t i = 0; i < sectors.size(); ++i) {
    EXPECT_GE(sectors[i], 2) << "a seen, well-tinted sector was kept";
    for (size_t j = 0; j < i; ++j) {
      const int d = std::abs(sectors[i] - sectors[j]) % 8;
      EXPECT_GT(std::min(d, 8 - d), 1) << "adjacent sectors kept";
    }
  }
  EXPECT_FALSE(v.done);
  EXPECT_NE(v.reason.find("offline rules"), std::string::npos);
}

TEST(OfflineRules, GuardrailMostlyTintedIsDoneWithAtMostOneMore) {
  // Seen all round and tinted: done, nothing more (the top is mapped).
  Verdict v = offlineVerdict(factsSeenFrom({0, 1, 2, 3, 4, 5, 6, 7}, 0.9));
  EXPECT_TRUE(v.done);
  EXPECT_TRUE(v.keep.empty());
  // The same, but the camera shows the object 1.5 m above the mapped top: one more view.
  ConsultFacts f = factsSeenFrom({0, 1, 2, 3, 4, 5, 6, 7}, 0.9);
  f.visible_top_z = 3.5;
  v = offlineVerdict(f);
  EXPECT_TRUE(v.done);
  EXPECT_EQ(v.keep.size(), 1u);
}

TEST(OfflineRules, HeartbeatIsStaleWhenAKeptCandidateWasVisited) {
  Request r;
  r.kind = CallKind::kHeartbeat;
  r.facts = factsSeenFrom({0}, 0.5);
  r.facts.kept_ids = {3, 6};
  std::string err;
  EXPECT_TRUE(parseHeartbeat(OfflineProvider().complete(r).content, &err)->ok());
  r.facts.table[5].sector_open = false;  // candidate 6 visited
  EXPECT_FALSE(parseHeartbeat(OfflineProvider().complete(r).content, &err)->ok());
  r.facts.verdict_done = true;  // a done verdict does not wait on its candidates
  EXPECT_TRUE(parseHeartbeat(OfflineProvider().complete(r).content, &err)->ok());
}

TEST(Prompt, ConsultNamesEveryFieldThePaperLists) {
  ConsultFacts f = factsSeenFrom({0, 1}, 0.6);
  SensorGeometry g;
  g.pitches_rad = f.pitches_rad;
  g.rolls_rad = {0.0};
  g.standoffs_m = {3, 4, 5};
  f.table[0].reach_height_m = {2.0, 1.9, 1.0};
  ObjectHistory h;
  h.first_seen_s = 12.0;
  h.t_s = 40.0;
  h.consult_count = 1;
  h.records.push_back({20.0, {3}, 0.7, false, "keep the far side", "accepted"});
  const std::string p = consultPrompt(f, g, h);
  for (const char* field :
       {"## Sensor geometry", "elevation band", "standoffs", "class 'forklift'", "Mapped history", "first seen at t = 12.0",
        "## Sector observation states", "| 1 | yes |", "## Previous consults (1 so far)", "keep [3]",
        "keep the far side", "## Candidate table", "reach at pitch -30", "S px2", "G posture voxels", "Guardrail",
        "mostly tinted", "at most 3", "\"done\""}) {
    EXPECT_NE(p.find(field), std::string::npos) << "missing: " << field;
  }
  const std::string hb = heartbeatPrompt(f, h);
  EXPECT_NE(hb.find("\"ok\""), std::string::npos);
  EXPECT_EQ(hb.find("sector_K"), std::string::npos);  // heartbeats show the map crop only
}

}  // namespace
}  // namespace pose::vlm
