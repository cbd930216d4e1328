/// @file
/// @brief Datasets (DESIGN §4): a folder with dataset.json and shards/NNNNN/ of sequence files,
/// each shard complete once its index.json exists. The loader the trainer reads them with.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gears/core/sequence.hpp"
#include "gears/hand/hand_model.hpp"

namespace gears {

/// Version of the dataset.json / index.json layout written by this code.
constexpr int kDatasetFormatVersion = 1;

/// The three splits, in this order.
const std::vector<std::string>& dataset_splits();

/// One object of a dataset (dataset.json "objects").
struct DatasetObject {
  std::string name;           ///< unique within the dataset
  std::string split;          ///< "train", "val" or "test"
  std::string mesh;           ///< template mesh, relative to the dataset folder
  std::string mesh_mirrored;  ///< its mirror image (for left-hand clips); may be empty
  std::string source;         ///< "procedural", or the file it was imported from
  std::string kind;           ///< procedural kind ("mug"), empty for imported meshes
  double size = 0;            ///< largest extent, m
  uint64_t seed = 0;          ///< procedural seed
  /// A resized copy made by make-data's grasp transfer (paper §4.1): the object it was
  /// scaled from, and by how much (0 when not a copy).
  std::string transfer_of;
  double scale = 0;
};

/// One sequence file of a dataset (a shard's index.json entry).
struct DatasetEntry {
  std::string file;    ///< relative to the dataset folder
  std::string object;  ///< DatasetObject::name
  std::string split;
  std::string side;  ///< "right" or "left"
  int shard = 0;
  int frames = 0;
  int grasp = -1;                ///< grasp index within the object (−1 if not from a grasp)
  int grasp_frame = -1;          ///< frame of the static grasp (−1 if none)
  double grasp_penetration = 0;  ///< m
  double grasp_volume = 0;       ///< m³
  int grasp_fingers = 0;         ///< fingers in contact
  double max_intersection = 0;   ///< m³ over the reach
};

/// A training window: frames [start, start + length) of sequence `sequence` (Dataset index).
struct SequenceWindow {
  int sequence = 0;
  int start = 0;
};

/// A dataset opened for reading: the manifest and the entries of every complete shard.
class Dataset {
 public:
  /// Reads DIR/dataset.json and each listed shard's index.json; shards without index.json are
  /// incomplete and skipped with a warning. Throws gears::Error naming the file and key on a
  /// missing or malformed manifest, or an unknown format version.
  static Dataset open(const std::string& dir);

  const std::string& dir() const { return m_dir; }
  int format_version() const { return m_version; }
  uint64_t seed() const { return m_seed; }
  bool complete() const { return m_complete; }
  int num_shards() const { return m_num_shards; }
  int num_complete_shards() const { return m_complete_shards; }
  const std::vector<DatasetObject>& objects() const { return m_objects; }
  /// The object called `name`; gears::Error if absent.
  const DatasetObject& object(const std::string& name) const;
  /// Hand model files (relative to the folder; empty when the dataset ships none).
  const std::string& right_hand() const { return m_right_hand; }
  const std::string& left_hand() const { return m_left_hand; }

  int size() const { return static_cast<int>(m_entries.size()); }
  const std::vector<DatasetEntry>& entries() const { return m_entries; }
  const DatasetEntry& entry(int i) const;
  /// Indices (into entries()) of the sequences of one split, in file order; "all": every
  /// sequence (e.g. a dataset of objects that are all new to a model).
  std::vector<int> sequences(const std::string& split) const;
  /// Absolute path of sequence i.
  std::string path(int i) const;
  /// Reads sequence i (read_sequence; obj_mesh stays relative to the sequence file).
  Sequence read(int i) const;
  /// The absolute path of sequence i's object mesh.
  std::string mesh_path(int i) const;

  /// Windows of `length` frames every `stride` frames over the given sequences (the authors'
  /// 30 / 15): starts 0, stride, … while start + length ≤ frames; sequences shorter than one
  /// window give none.
  std::vector<SequenceWindow> windows(const std::vector<int>& sequences, int length = 30,
                                      int stride = 15) const;

 private:
  std::string m_dir;
  int m_version = 0;
  uint64_t m_seed = 0;
  bool m_complete = false;
  int m_num_shards = 0;
  int m_complete_shards = 0;
  std::string m_right_hand, m_left_hand;
  std::vector<DatasetObject> m_objects;
  std::vector<DatasetEntry> m_entries;
};

/// A multi-line human summary of the dataset at `dir` (for `gears info DIR`): generator and
/// seed, objects and sequences per split and side, shards complete, frames and 30/15 windows,
/// the grasp-quality distribution and the rejection counts of the run.
std::string describe_dataset(const std::string& dir);

/// The right hand of a dataset: its shipped right_hand file, else `fallback` (a path, or empty
/// for the open hand).
HandModel dataset_right_hand(const Dataset& dataset, const std::string& fallback = "");

}  // namespace gears
