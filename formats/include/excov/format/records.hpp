// On-disk records of an excov table file (format 2.x). docs/format.md is the
// byte-by-byte specification; this header is its executable twin, and every
// record's size and field offsets are pinned with static_asserts so that a
// compiler or ABI change can never silently move a byte.
//
// All integers are little-endian. Records are read in place from a mapping, so
// the host must be little-endian too (x86-64 and aarch64 are).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>

namespace excov::format {

static_assert(std::endian::native == std::endian::little,
              "excov table files are little-endian and read in place");

// PNG-style magic: a non-ASCII first byte catches 7-bit transfers, CR LF and
// the lone LF catch newline translation, 0x1A stops `type` on DOS.
inline constexpr unsigned char kMagic[8] = {0x89, 'E', 'X', 'C', '\r', '\n', 0x1A, '\n'};
// 2.0: occluder voxels (VoxelRecord::flags) and reserved fields that must be 0.
inline constexpr std::uint16_t kFormatMajor = 2;  // incompatible layout changes
inline constexpr std::uint16_t kFormatMinor = 0;  // additive changes (new sections)
inline constexpr std::uint64_t kSectionAlignment = 64;

// Section types. Per-frustum sections carry the frustum number in `index`.
enum class SectionType : std::uint32_t {
  kMetadata = 1,          // one TableMetadata
  kProvenance = 2,        // bytes: Boost.Serialization XML of the config + generator version
  kYaws = 3,              // YawRecord[yaw_count]
  kPrimitives = 4,        // PrimitiveRecord[primitive_count], grouped by start yaw
  kSwathVoxels = 5,       // VoxelOffset[], CSR-indexed by PrimitiveRecord::swath_end
  kFrustums = 6,          // FrustumRecord[frustum_count]
  kFrustumVoxels = 16,    // VoxelRecord[voxel_count], sorted by distance
  kFrustumOcclusion = 17, // OccludedIndex[], CSR-indexed by VoxelRecord::occluded_end
  kFrustumFaces = 18,     // FaceRecord[], CSR-indexed by VoxelRecord::face_end
  kFrustumSpans = 19,     // SpanRecord[], CSR-indexed by FaceRecord::span_end
};

struct FileHeader {
  unsigned char magic[8];
  std::uint16_t major;
  std::uint16_t minor;
  std::uint32_t header_size;           // sizeof(FileHeader) for 2.x
  std::uint64_t file_size;             // whole file, bytes
  std::uint64_t section_table_offset;  // 64-aligned
  std::uint32_t section_count;
  std::uint32_t section_entry_size;    // sizeof(SectionEntry) for 2.x
  std::uint64_t config_signature;      // FNV-1a 64 of the canonical config YAML (config_to_yaml)
  std::uint32_t section_table_crc;     // CRC-32C of the section table bytes
  std::uint32_t flags;                 // 0 in 2.0
  std::uint32_t reserved;              // 0
  std::uint32_t header_crc;            // CRC-32C of bytes [0, 60)
};
static_assert(sizeof(FileHeader) == 64);
static_assert(offsetof(FileHeader, file_size) == 16);
static_assert(offsetof(FileHeader, config_signature) == 40);
static_assert(offsetof(FileHeader, header_crc) == 60);

struct SectionEntry {
  std::uint32_t type;          // SectionType
  std::uint32_t index;         // frustum number for per-frustum sections, else 0
  std::uint64_t offset;        // from file start, 64-aligned
  std::uint64_t size;          // bytes == count * element_size
  std::uint32_t element_size;  // record size this file was written with
  std::uint32_t crc;           // CRC-32C of the section's `size` bytes
  std::uint64_t count;         // number of records
  std::uint64_t reserved;      // 0
};
static_assert(sizeof(SectionEntry) == 48);
static_assert(offsetof(SectionEntry, count) == 32);

// Lengths are integer micrometres, angles integer micro-degrees: the runtime
// never needs floating point to use a table.
struct TableMetadata {
  std::uint32_t voxel_size_um;
  std::uint32_t lattice_spacing_voxels;  // lattice step m, in voxels
  std::uint16_t image_width;
  std::uint16_t image_height;
  std::uint16_t yaw_count;
  std::uint16_t frustum_count;
  std::uint32_t depth_near_um;
  std::uint32_t depth_far_um;
  std::uint32_t coverage_far_um;         // faces stored only for voxels nearer than this
  std::uint32_t theta_max_udeg;
  std::uint32_t min_face_pixels;         // p
  std::uint32_t primitive_count;
  std::uint32_t max_frustum_voxels;      // max over frustums of |V_psi| (occluders not counted): max(I)
  std::int16_t offset_min[3];            // bounding box of all frustum offsets, all yaws (x,y,z)
  std::int16_t offset_max[3];
  std::uint32_t swath_voxel_count;
  std::uint32_t max_voxel_records;       // max over frustums of voxel_count (V_psi and occluders): scratch sizing
  std::uint32_t reserved[16];
};
static_assert(sizeof(TableMetadata) == 128);
static_assert(offsetof(TableMetadata, offset_min) == 44);
static_assert(offsetof(TableMetadata, swath_voxel_count) == 56);
static_assert(offsetof(TableMetadata, max_voxel_records) == 60);

struct YawRecord {
  std::int32_t angle_udeg;       // [0, 360e6), counter-clockwise from world +x
  std::int16_t heading_x;        // integer heading vector; (0,0) for an explicit angle off the axes
  std::int16_t heading_y;
  std::uint16_t frustum;         // stored frustum this yaw uses
  std::uint8_t quarter_turns;    // rotate the frustum's offsets by this many +90 deg about z
  std::uint8_t reserved;
  std::uint32_t primitive_end;   // CSR: primitives [prev end, end) start at this yaw
};
static_assert(sizeof(YawRecord) == 16);

enum class PrimitiveKind : std::uint8_t { kTurn = 0, kStraight = 1 };

struct PrimitiveRecord {
  std::uint16_t start_yaw;
  std::uint16_t end_yaw;
  std::int16_t dx, dy, dz;       // end offset in voxels (multiples of the lattice spacing)
  std::uint8_t kind;             // PrimitiveKind
  std::uint8_t reserved0;
  std::uint32_t cost_ms;         // integer edge cost: time at the configured speed / yaw rate
  std::uint32_t length_um;       // translation length, for path-length reports
  std::uint32_t swath_end;       // CSR into kSwathVoxels
  std::uint32_t reserved1[2];
};
static_assert(sizeof(PrimitiveRecord) == 32);
static_assert(offsetof(PrimitiveRecord, cost_ms) == 12);

struct VoxelOffset {
  std::int16_t dx, dy, dz;
  std::int16_t reserved;
};
static_assert(sizeof(VoxelOffset) == 8);

struct FrustumRecord {
  std::uint32_t voxel_count;           // V_psi and occluder voxels together
  std::uint32_t coverage_voxel_count;  // prefix of the voxels nearer than coverage_far
  std::uint32_t occlusion_count;       // sum over voxels of |O(v)|
  std::uint32_t face_count;
  std::uint32_t span_count;
  std::int32_t camera_um[3];           // camera centre relative to the MAV voxel's centre
  std::uint32_t occluder_count;        // voxels flagged kVoxelOccluder; |V_psi| = voxel_count - occluder_count
  std::uint32_t reserved[7];
};
static_assert(sizeof(FrustumRecord) == 64);
static_assert(offsetof(FrustumRecord, occluder_count) == 32);

// VoxelRecord::flags. An occluder is a voxel outside V_psi whose closed cube
// meets the camera's view volume and matters: it hides a V_psi voxel or shows
// a face pixel. It never counts toward I(s); it hides what lies behind it.
inline constexpr std::uint16_t kVoxelOccluder = 1u;

struct VoxelRecord {
  std::int16_t dx, dy, dz;       // offset from the voxel holding the MAV position
  std::uint16_t flags;           // kVoxelOccluder; other bits 0
  std::uint32_t distance_um;     // camera centre to voxel centre, non-decreasing
  std::uint32_t occluded_end;    // CSR into kFrustumOcclusion: O(v), the voxels v hides
  std::uint32_t face_end;        // CSR into kFrustumFaces
};
static_assert(sizeof(VoxelRecord) == 20);
static_assert(offsetof(VoxelRecord, flags) == 6);

// The occlusion list O(v) of Alg. 1: every V_psi voxel u != v whose segment
// from the camera centre to u's centre meets v's closed cube, i.e. what v
// would hide if it were occupied. Strictly increasing indices, never of an
// occluder (occluders are not counted, so nothing needs to know they are hidden).
using OccludedIndex = std::uint32_t;

// Face directions in the frustum's own frame; a quarter turn maps them.
enum class FaceDir : std::uint8_t { kNegX = 0, kPosX = 1, kNegY = 2, kPosY = 3, kNegZ = 4, kPosZ = 5 };
// FaceRecord::flags: angle < theta_max, pixels >= p, and the voxel's centre
// beyond the near plane (faces nearer than the camera measures never count).
inline constexpr std::uint8_t kFaceGood = 1u;

// A candidate face (camera on its outer side) with at least one pixel.
struct FaceRecord {
  std::uint8_t dir;              // FaceDir
  std::uint8_t flags;            // kFaceGood
  std::uint16_t reserved;
  std::uint32_t span_end;        // CSR into kFrustumSpans
  std::uint32_t pixel_count;     // sum of its span lengths
};
static_assert(sizeof(FaceRecord) == 12);

// Pixels [x_begin, x_end) of image row `row` (pixel centres inside the face).
struct SpanRecord {
  std::uint16_t row;
  std::uint16_t x_begin;
  std::uint16_t x_end;
};
static_assert(sizeof(SpanRecord) == 6);

// Quarter turn of a face direction: +x -> +y -> -x -> -y -> +x; z unchanged.
constexpr FaceDir rotate_quarter(FaceDir d, unsigned quarter_turns) {
  constexpr FaceDir next[6] = {FaceDir::kNegY, FaceDir::kPosY, FaceDir::kPosX,
                               FaceDir::kNegX, FaceDir::kNegZ, FaceDir::kPosZ};
  for (unsigned i = 0; i < (quarter_turns & 3u); ++i) d = next[static_cast<unsigned>(d)];
  return d;
}

// Quarter turn of an xy voxel offset about the MAV voxel's vertical axis.
constexpr void rotate_quarter(int& dx, int& dy, unsigned quarter_turns) {
  for (unsigned i = 0; i < (quarter_turns & 3u); ++i) {
    const int t = dx;
    dx = -dy;
    dy = t;
  }
}

}  // namespace excov::format
