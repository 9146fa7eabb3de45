#include "pose/semantic/object_snapshot.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>

#include <opencv2/imgcodecs.hpp>

#include "pose/core/byte_io.hpp"

namespace pose::semantic {
namespace {

constexpr std::array<char, 8> kMagic = {'P', 'O', 'S', 'E', 'O', 'B', 'J', 'S'};

uint32_t crcOf(const char* data, size_t n) {
  return static_cast<uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(n)));
}

void putImage(ByteWriter& w, const cv::Mat& m) {
  std::vector<uchar> png;
  if (!m.empty()) cv::imencode(".png", m, png);
  w.putString(std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

cv::Mat getImage(ByteReader& r, const std::string& field, int flags) {
  const std::string png = r.getString(field);
  if (png.empty()) return {};
  const cv::Mat raw(1, static_cast<int>(png.size()), CV_8UC1, const_cast<char*>(png.data()));
  cv::Mat m = cv::imdecode(raw, flags);
  if (m.empty()) throw FormatError(r.what() + ": " + field + " is not a PNG");
  return m;
}

void putIsometry(ByteWriter& w, const Isometry3d& T) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) w.put(T.matrix()(i, j));
}

Isometry3d getIsometry(ByteReader& r, const std::string& field) {
  Isometry3d T = Isometry3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) T.matrix()(i, j) = r.get<double>(field);
  return T;
}

void putBox(ByteWriter& w, const AlignedBox3d& b) {
  for (int k = 0; k < 3; ++k) w.put(b.min()[k]);
  for (int k = 0; k < 3; ++k) w.put(b.max()[k]);
}

AlignedBox3d getBox(ByteReader& r, const std::string& field) {
  AlignedBox3d b;
  for (int k = 0; k < 3; ++k) b.min()[k] = r.get<double>(field);
  for (int k = 0; k < 3; ++k) b.max()[k] = r.get<double>(field);
  return b;
}

/// A count read from the file, refused when it cannot fit the bytes left.
uint64_t getCount(ByteReader& r, const std::string& field, size_t min_bytes_each) {
  const auto n = r.get<uint64_t>(field);
  if (min_bytes_each > 0 && n > r.remaining() / min_bytes_each) {
    throw FormatError(r.what() + " is truncated: " + field + " announces " + std::to_string(n) + " entries");
  }
  return n;
}

}  // namespace

/// Friend of ObjectModel and ObjectMap: the only code that sees their private state.
class ObjectSnapshotCodec {
 public:
  static void write(ByteWriter& w, const ObjectMap& m) {
    const ObjectMapOptions& o = m.options_;
    w.put(o.resolution_m);
    w.put(static_cast<int32_t>(o.num_sectors));
    w.put(o.box_inflation_m);
    w.put(o.min_voxel_overlap);
    w.put(o.merge_overlap);
    w.put(m.next_id_);
    for (size_t v : {m.stats_.detections, m.stats_.matched_by_voxels, m.stats_.matched_by_box, m.stats_.new_objects,
                     m.stats_.merges}) {
      w.put(static_cast<uint64_t>(v));
    }
    w.put(static_cast<uint64_t>(m.objects_.size()));
    for (const auto& obj : m.objects_) writeModel(w, *obj);
  }

  static ObjectMap read(ByteReader& r) {
    ObjectMapOptions o;
    o.resolution_m = r.get<double>("resolution_m");
    o.num_sectors = r.get<int32_t>("num_sectors");
    o.box_inflation_m = r.get<double>("box_inflation_m");
    o.min_voxel_overlap = r.get<double>("min_voxel_overlap");
    o.merge_overlap = r.get<double>("merge_overlap");
    if (!(o.resolution_m > 0) || o.num_sectors < 1 || o.num_sectors > 360) {
      throw FormatError(r.what() + " has invalid options (resolution " + std::to_string(o.resolution_m) + ", " +
                        std::to_string(o.num_sectors) + " sectors)");
    }
    ObjectMap m(o);
    m.next_id_ = r.get<uint32_t>("next_id");
    size_t* stats[] = {&m.stats_.detections, &m.stats_.matched_by_voxels, &m.stats_.matched_by_box,
                       &m.stats_.new_objects, &m.stats_.merges};
    for (size_t* v : stats) *v = static_cast<size_t>(r.get<uint64_t>("association stats"));
    const uint64_t n = getCount(r, "object count", 16);
    for (uint64_t i = 0; i < n; ++i) m.objects_.push_back(readModel(r, o, "object " + std::to_string(i)));
    return m;
  }

 private:
  static void writeModel(ByteWriter& w, const ObjectModel& obj) {
    w.put(obj.id_);
    w.put(obj.class_id_);
    std::vector<uint64_t> voxels(obj.voxels_.begin(), obj.voxels_.end());
    std::sort(voxels.begin(), voxels.end());
    w.put(static_cast<uint64_t>(voxels.size()));
    w.putBytes(voxels.data(), voxels.size() * sizeof(uint64_t));
    for (int k = 0; k < 3; ++k) w.put(obj.centre_sum_[k]);
    putBox(w, obj.box_);
    w.put(static_cast<uint64_t>(obj.cloud_.size()));
    w.putBytes(obj.cloud_.data(), obj.cloud_.size() * sizeof(Vector3f));
    w.put(static_cast<uint64_t>(obj.cloud_compacted_size_));
    w.put(static_cast<uint64_t>(obj.observations_));
    for (const SectorStats& s : obj.sectors_) {
      w.put(static_cast<uint8_t>(s.seen));
      w.put(static_cast<uint64_t>(s.observations));
      w.put(static_cast<uint64_t>(s.points));
      w.put(static_cast<uint64_t>(s.new_voxels));
      const KeyFrame& k = s.key_frame;
      for (int v : {k.roi.x, k.roi.y, k.roi.width, k.roi.height, k.mask_pixels}) w.put(static_cast<int32_t>(v));
      w.put(k.t_s);
      putIsometry(w, k.T_W_C);
      putImage(w, k.crop);
      putImage(w, k.mask);
    }
  }

  static std::unique_ptr<ObjectModel> readModel(ByteReader& r, const ObjectMapOptions& o, const std::string& where) {
    const auto id = r.get<uint32_t>(where + " id");
    const auto class_id = r.get<uint16_t>(where + " class");
    auto obj = std::make_unique<ObjectModel>(id, class_id, o.resolution_m, o.num_sectors);
    const uint64_t nv = getCount(r, where + " voxel count", sizeof(uint64_t));
    std::vector<uint64_t> voxels(nv);
    r.getBytes(voxels.data(), nv * sizeof(uint64_t), where + " voxels");
    obj->voxels_.insert(voxels.begin(), voxels.end());
    for (int k = 0; k < 3; ++k) obj->centre_sum_[k] = r.get<double>(where + " centre sum");
    obj->box_ = getBox(r, where + " box");
    const uint64_t nc = getCount(r, where + " cloud size", sizeof(Vector3f));
    obj->cloud_.resize(nc);
    r.getBytes(obj->cloud_.data(), nc * sizeof(Vector3f), where + " cloud");
    obj->cloud_compacted_size_ = static_cast<size_t>(r.get<uint64_t>(where + " compacted size"));
    obj->observations_ = static_cast<size_t>(r.get<uint64_t>(where + " observations"));
    for (size_t s = 0; s < obj->sectors_.size(); ++s) {
      const std::string f = where + " sector " + std::to_string(s);
      SectorStats& st = obj->sectors_[s];
      st.seen = r.get<uint8_t>(f) != 0;
      st.observations = static_cast<size_t>(r.get<uint64_t>(f));
      st.points = static_cast<size_t>(r.get<uint64_t>(f));
      st.new_voxels = static_cast<size_t>(r.get<uint64_t>(f));
      KeyFrame& k = st.key_frame;
      k.roi.x = r.get<int32_t>(f);
      k.roi.y = r.get<int32_t>(f);
      k.roi.width = r.get<int32_t>(f);
      k.roi.height = r.get<int32_t>(f);
      k.mask_pixels = r.get<int32_t>(f);
      k.t_s = r.get<double>(f);
      k.T_W_C = getIsometry(r, f + " key frame pose");
      k.crop = getImage(r, f + " key frame crop", cv::IMREAD_COLOR);
      k.mask = getImage(r, f + " key frame mask", cv::IMREAD_GRAYSCALE);
    }
    return obj;
  }
};

std::string encodeObjects(const ObjectMap& objects) {
  ByteWriter w;
  w.putBytes(kMagic.data(), kMagic.size());
  w.put(kObjectSnapshotVersion);
  ObjectSnapshotCodec::write(w, objects);
  w.put(crcOf(w.bytes().data() + kMagic.size(), w.bytes().size() - kMagic.size()));
  return w.take();
}

ObjectMap decodeObjects(std::string_view bytes, const std::string& source) {
  if (bytes.size() < kMagic.size() || std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0) {
    throw FormatError("'" + source + "' is not a POSE object snapshot (bad magic)");
  }
  ByteReader r(bytes, kMagic.size(), "object snapshot '" + source + "'");
  const auto version = r.get<uint32_t>("version");
  if (version != kObjectSnapshotVersion) {
    throw FormatError(r.what() + " has version " + std::to_string(version) + "; this build reads version " +
                      std::to_string(kObjectSnapshotVersion));
  }
  ObjectMap m = ObjectSnapshotCodec::read(r);
  const size_t payload_end = r.offset();
  const auto stored = r.get<uint32_t>("checksum");
  if (r.remaining() != 0) throw FormatError(r.what() + " has " + std::to_string(r.remaining()) + " trailing bytes");
  if (crcOf(bytes.data() + kMagic.size(), payload_end - kMagic.size()) != stored) {
    throw FormatError(r.what() + " is corrupt (checksum mismatch)");
  }
  return m;
}

}  // namespace pose::semantic
