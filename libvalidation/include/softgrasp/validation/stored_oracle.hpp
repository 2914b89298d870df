#pragma once
// The oracle of an earlier benchmark run, read back from its files
// (`<label>.csv` and `<label>_histories.csv`, bench_protocol.hpp), so a
// planner variant can be judged against the same exhaustive closed loops
// in seconds instead of hours (`softgrasp bench planner --oracle-from DIR`).
//
// What is stored is every candidate set's e_f history; the stop of each run
// is recovered by applying the loop's stopping rule (sim::ClosedLoopOptions) to
// its history: converged, stalled or at the step limit exactly at its last
// observation and at none before. A history that ends without the rule
// firing was a failed run (world or controller: the files do not say which;
// it is stored as kWorldFailed and ranked last, as the oracle ranks every
// failure). A history on which the rule fires earlier than its end means
// the run used other loop options: a core::InputError, not a silent mismatch.
// The forced node(s) of each stored target must match the trial's: the
// targets are remade from the seed, so this checks seed, scene and source.
//
// Offline tooling: allocates, throws core::InputError naming the file and line.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/sim/closed_loop.hpp"
#include "softgrasp/validation/bench_protocol.hpp"

namespace softgrasp::validation {

struct StoredTrial {
  /// "a+b" tags of the forced set, as written.
  std::string forced;
  double oracle_ms = 0.0;
  /// Candidate-set label ("12" or "12+284") → e_f history (m²).
  std::map<std::string, std::vector<double>> histories;
};

struct StoredOracle {
  std::filesystem::path csv;
  std::filesystem::path histories_csv;
  std::map<int, StoredTrial> trials;
};

/// Reads DIR/<label>.csv and DIR/<label>_histories.csv.
[[nodiscard]] StoredOracle load_stored_oracle(const std::filesystem::path& dir, const std::string& label);

/// The stop of a stored run by the loop's rule (see the header comment);
/// throws core::InputError (naming `where`) if the rule fires before the end.
[[nodiscard]] sim::LoopStop stored_stop(const std::vector<double>& history, int num_features,
                                        const sim::ClosedLoopOptions& loop, const std::string& where);

/// The oracle entries of trial `index` for every candidate set of `arms`, in
/// enumeration order (as evaluate_target runs them), and the stored oracle
/// time. Throws core::InputError if the trial or a set is missing, or its forced
/// set differs from `forced_label`.
[[nodiscard]] std::vector<OracleEntry> stored_entries(const StoredOracle& stored, const fem::Scene& scene,
                                                      int index, int arms, int num_features,
                                                      const std::string& forced_label,
                                                      const sim::ClosedLoopOptions& loop, bool keep_histories,
                                                      double& oracle_ms);

}  // namespace softgrasp::validation
