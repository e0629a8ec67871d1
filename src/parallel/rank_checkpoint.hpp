// rank_checkpoint.hpp: checkpoints of a run on R ranks, readable on any R' (1 included). The file is
// the one process's: the first rank writes it (serial HDF5) with every rank's particles gathered
// and every accumulator summed; on restart each rank reads it and keeps its block of ids and, on
// the first rank only, the sums. What each array is follows from its name (share_of): the state's
// one list (visit_state, simulation_run.hpp) stays the same for both archives.
#pragma once
#include <cstdint>
#include <cstring>
#include <optional>
#include <type_traits>
#include <string>
#include <vector>

#include "checkpoint.hpp"
#include "communicator.hpp"
#include "io_error.hpp"
#include "rank_reduction.hpp"
#include "root_output.hpp"
#include "zone_series.hpp"

namespace spoutflow {

namespace rank_checkpoint_detail {

enum class Share {
  per_particle,   // one entry per particle: gathered in rank order / the rows of the rank's ids
  summed,         // an integer accumulator: summed over ranks / the first rank's, zero elsewhere
  moments,        // zone_moments, 128-bit words: summed as 128-bit integers / as summed
  series,         // the time series rows: summed but the sample instants / likewise
  same,           // the same on every rank (step, lattice, counts of sample instants): the first rank's / read by all
};

inline bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

inline Share share_of(const std::string& name) {
  if (starts_with(name, "particles/")) return Share::per_particle;
  if (name == "series/rows") return Share::series;
  if (!starts_with(name, "statistics/")) return Share::same;
  const std::string label = name.substr(std::string("statistics/spoutflow::stats::").size());
  if (label == "pass_start" || label == "last_entry" || label == "passes") return Share::per_particle;
  if (label == "samples") return Share::same;
  if (label == "zone_moments") return Share::moments;
  static const char* const summed[] = {"events",    "cycle_hist", "residence_hist", "trunc_hist", "vz_hist",
                                       "height_count", "height_vz", "radius_count",   "radius_vz",  "conc_count",
                                       "impacts",   "push_tally"};
  for (const char* a : summed)
    if (label == a) return Share::summed;
  // a new accumulator must say how ranks share it, not be guessed
  throw IoError("checkpoint: " + name + " is not known to rank_checkpoint.hpp's share_of");
}

}  // namespace rank_checkpoint_detail

class RankCheckpointWriter {
 public:
  static constexpr bool loading = false;
  RankCheckpointWriter(const Communicator& ranks, const std::string& path, const std::string& scene_text,
                       const std::string& version)
      : ranks_(ranks) {
    root([&] { out_.emplace(path, scene_text, version); });
  }

  template <class View>
  void io(const std::string& name, const View& v) {
    using namespace rank_checkpoint_detail;
    using T = std::remove_const_t<typename View::value_type>;
    switch (share_of(name)) {
      case Share::per_particle: {
        if constexpr (unsigned(View::rank) == 1) {
          const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
          const std::vector<unsigned char> all = ranks_.gather_bytes(h.data(), h.span() * sizeof(T));
          root([&] {
            std::vector<T> values(all.size() / sizeof(T));
            if (!values.empty()) std::memcpy(static_cast<void*>(values.data()), all.data(), all.size());
            out_->io_array(name, values.data(), values.size());
          });
          return;
        } else {
          throw IoError("checkpoint: " + name + " is per particle but not one-dimensional");
        }
      }
      case Share::summed:
      case Share::moments: {
        if constexpr (std::is_same_v<T, std::int64_t>) {
          auto h = Kokkos::create_mirror(Kokkos::HostSpace(), v);   // a copy, also of a host View: the run's own
          Kokkos::deep_copy(h, v);                                  // accumulators stay its rank's
          bool summed = false;
          if constexpr (unsigned(View::rank) == 2) {
            if (share_of(name) == Share::moments) {
              sum_zone_moments(ranks_, h);
              summed = true;
            }
          }
          if (!summed) ranks_.sum(h.data(), h.span());
          root([&] { out_->io(name, h); });
          return;
        } else {
          throw IoError("checkpoint: " + name + " is not an integer accumulator");
        }
      }
      case Share::series:
      case Share::same:
        root([&] { out_->io(name, v); });
        return;
    }
  }
  template <class T>
  void io_array(const std::string& name, T* data, std::size_t n) {
    if constexpr (std::is_same_v<T, std::int64_t>) {
      if (rank_checkpoint_detail::share_of(name) == rank_checkpoint_detail::Share::series) {
        std::vector<std::int64_t> rows(data, data + n);
        sum_series_rows(ranks_, rows.data(), n);
        root([&] { out_->io_array(name, rows.data(), n); });
        return;
      }
    }
    root([&] { out_->io_array(name, data, n); });
  }
  template <class T>
  void io_scalar(const std::string& name, T& value) {
    io_array(name, &value, 1);
  }
  void commit() {
    root([&] { out_->commit(); });
  }

 private:
  // The first rank's file work; a failure there ends every rank (the others are in the next gather).
  template <class F>
  void root(F&& f) {
    root_output(ranks_, f);
  }
  const Communicator& ranks_;
  std::optional<CheckpointWriter> out_;
};

class RankCheckpointReader {
 public:
  static constexpr bool loading = true;
  // Opens and verifies the checkpoint (CheckpointReader) and finds the rows of this rank's ids:
  // the file must hold `total` particles with the ids 0..total-1, each once.
  RankCheckpointReader(const Communicator& ranks, const IdBlock& block, std::uint64_t total, const std::string& path,
                       const std::string& scene_text, const std::string& version)
      : ranks_(ranks), in_(path, scene_text, version) {
    std::vector<std::uint32_t> ids(total);
    in_.io_array("particles/id", ids.data(), ids.size());
    std::vector<bool> seen(total, false);
    for (std::size_t r = 0; r < ids.size(); ++r) {
      if (ids[r] >= total || seen[ids[r]])
        throw IoError(path + ": particles/id holds " + std::to_string(ids[r]) + " at row " + std::to_string(r) +
                      ": the ids of " + std::to_string(total) + " particles must be 0.." + std::to_string(total - 1) +
                      ", each once (a damaged or foreign checkpoint)");
      seen[ids[r]] = true;
      if (ids[r] >= block.first && ids[r] < block.first + block.count) rows_.push_back(r);
    }
    total_ = total;
  }

  template <class View>
  void io(const std::string& name, const View& v) {
    using namespace rank_checkpoint_detail;
    using T = std::remove_const_t<typename View::value_type>;
    const Share share = share_of(name);
    if (share == Share::per_particle) {
      if constexpr (unsigned(View::rank) == 1) {
        // an empty array (spin not tracked, tracking off) is empty in the file too
        std::vector<T> all(v.extent(0) == 0 ? 0 : total_);
        if (!all.empty()) in_.io_array(name, all.data(), all.size());
        auto h = Kokkos::create_mirror_view(v);
        for (std::size_t k = 0; k < h.extent(0); ++k) h(k) = all[rows_[k]];
        Kokkos::deep_copy(v, h);
        return;
      } else {
        throw IoError(in_.path() + ": " + name + " is per particle but not one-dimensional");
      }
    }
    in_.io(name, v);
    if ((share == Share::summed || share == Share::moments) && !ranks_.root()) Kokkos::deep_copy(v, T(0));
  }
  template <class T>
  void io_array(const std::string& name, T* data, std::size_t n) {
    in_.io_array(name, data, n);
    if constexpr (std::is_same_v<T, std::int64_t>) {
      if (rank_checkpoint_detail::share_of(name) == rank_checkpoint_detail::Share::series && !ranks_.root())
        for (std::size_t k = 0; k < n; ++k)
          if (k % zser::fields != std::size_t(zser::samples)) data[k] = 0;
    }
  }
  template <class T>
  void io_scalar(const std::string& name, T& value) {
    io_array(name, &value, 1);
  }
  const std::string& path() const { return in_.path(); }

 private:
  const Communicator& ranks_;
  CheckpointReader in_;
  std::vector<std::size_t> rows_;   // the file rows of this rank's ids, in file order
  std::uint64_t total_ = 0;
};

}  // namespace spoutflow
