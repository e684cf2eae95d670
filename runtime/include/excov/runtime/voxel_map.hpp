// The default occupancy map: dense 16^3 blocks in a hash map keyed by block
// index. Per voxel a 16-bit integer log-odds value and one byte holding the
// label (2 bits) and the six observed-face bits. Unallocated blocks are
// unknown. Satisfies GatheringMap: gather() copies a box of voxels in 16-byte
// runs, one hash lookup per block, which is what the queries need.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>
#include <unordered_map>

#include "excov/runtime/occupancy_map.hpp"
#include "excov/runtime/voxel_key.hpp"

namespace excov {

class VoxelMap {
 public:
  static constexpr int kBlockBits = 4;  // 16 voxels per block edge
  static constexpr int kBlockEdge = 1 << kBlockBits;
  static constexpr int kBlockVoxels = kBlockEdge * kBlockEdge * kBlockEdge;
  struct Block;  // below

  // Log-odds in units of 1/256 (so +/-32767 is +/-128 in natural log-odds),
  // clamped to [min, max] as in OctoMap.
  struct LogOddsLimits {
    std::int16_t min = -512, max = 896;  // ~ p 0.12 .. 0.97
  };

  explicit VoxelMap(std::uint32_t voxel_size_um);
  VoxelMap(std::uint32_t voxel_size_um, LogOddsLimits limits);

  [[nodiscard]] std::uint32_t voxel_size_um() const { return voxel_um_; }
  [[nodiscard]] KeyBox key_range() const { return kKeyRange; }

  [[nodiscard]] Label label(VoxelKey k) const;
  [[nodiscard]] std::uint8_t observed_faces(VoxelKey k) const;

  // label() that remembers the last block it looked up: one hash lookup per
  // block a run of nearby keys visits instead of one per key (a swath check
  // reads a few hundred voxels of a few blocks). Valid while the map is not
  // written; one per thread (CursorMap).
  class Cursor {
   public:
    explicit Cursor(const VoxelMap& m) : map_(&m) {}
    [[nodiscard]] Label label(VoxelKey k) {
      if (!kKeyRange.contains(k)) return Label::kUnknown;
      const std::uint64_t id = block_id(k.x >> kBlockBits, k.y >> kBlockBits, k.z >> kBlockBits);
      if (id != id_) {
        id_ = id;
        block_ = map_->find_block(id);
      }
      return block_ ? static_cast<Label>(block_->state[local(k)] & 3u) : Label::kUnknown;
    }

   private:
    const VoxelMap* map_;
    std::uint64_t id_ = ~std::uint64_t{0};  // no block id has every bit set
    const Block* block_ = nullptr;
  };
  [[nodiscard]] Cursor cursor() const { return Cursor(*this); }
  [[nodiscard]] std::int16_t log_odds(VoxelKey k) const;

  // Sets a label directly (tests, ground truth, map import). Keys outside
  // key_range() are ignored.
  void set_label(VoxelKey k, Label l);
  // Adds `delta` to the voxel's log-odds (clamped); the voxel becomes known:
  // occupied when log-odds > 0, else free.
  void integrate(VoxelKey k, std::int16_t delta);
  void mark_faces_observed(VoxelKey k, std::uint8_t faces);
  void clear_observed_faces();

  // The blocks (as key boxes, each once) where some voxel's label changed
  // since the last call; the 4^3 cells (runs of them along x, as boxes)
  // where a free voxel stopped being free (left_free) and where a voxel
  // became free (freed); the voxels that stopped being occupied or became
  // unknown (opened); and forgets them: what a cache of values computed
  // from labels must drop (gain_cache.hpp, edge_cache.hpp). The lists but
  // the first are finer because a scan changes a few voxels of many blocks
  // (surfaces seen at a new angle, a beam's noise near them), and there the
  // I(s) cache drops an entry (a re-walk) instead of keeping it as a bound,
  // and the edge cache checks moves again. One consumer per map.
  LabelChanges take_label_changes();

  [[nodiscard]] std::size_t block_count() const { return blocks_.size(); }
  [[nodiscard]] std::size_t memory_bytes() const { return blocks_.size() * sizeof(Block); }

  struct Block {
    std::int16_t log_odds[kBlockVoxels];
    std::uint8_t state[kBlockVoxels];  // bits 0-1 Label, bits 2-7 observed faces
    std::uint8_t label_changed;        // since the last take_label_changes(): kListed, kOpened
    std::uint64_t freed_cells;         // which 4^3 cells had a voxel become free (bit (z * 4 + y) * 4 + x)
    std::uint64_t left_free_cells;     // which had a free voxel stop being free (the same bits)
    std::uint64_t opened[kBlockVoxels / 64];  // with kOpened, per 4^3 cell (as above): which voxels opened (the same bits)
  };

  // Dense copy of a box (see GatheringMap): block by block, 16-byte runs.
  void gather(const KeyBox& box, std::uint8_t* out) const;
  // The same with the unknown voxels outside `volume` free
  // (VolumeGatheringMap, GainView's rule): a never-written block outside
  // it is copied free, a block that straddles it is mended as it is copied.
  void gather(const KeyBox& box, std::uint8_t* out, const KeyBox& volume) const;

 private:
  void gather_within(const KeyBox& box, std::uint8_t* out, const KeyBox* volume) const;  // volume: none when null
  static std::uint64_t block_id(std::int32_t bx, std::int32_t by, std::int32_t bz);
  static int local(VoxelKey k);
  [[nodiscard]] const Block* find(VoxelKey k) const;
  [[nodiscard]] const Block* find_block(std::uint64_t id) const;
  Block* get_or_add(VoxelKey k);
  static constexpr std::uint8_t kListed = 1, kOpened = 2;
  void note_label_change(Block* b, VoxelKey k, unsigned from, unsigned to);

  std::uint32_t voxel_um_;
  LogOddsLimits limits_;
  std::unordered_map<std::uint64_t, std::unique_ptr<Block>> blocks_;
  std::vector<VoxelKey> label_changes_;  // a voxel of each block whose label changed
};

static_assert(VolumeGatheringMap<VoxelMap>);

}  // namespace excov
