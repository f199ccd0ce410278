// Run outputs in a folder: history.csv, wingtips.csv, summary.json and the
// resolved case. Files are written into DIR.partial and the folder is renamed
// to DIR only at the end, so a failed or bad run never leaves anything that
// looks like a result; a diverged run keeps its history up to the last good
// step in DIR with status "diverged" in summary.json.
#pragma once

#include "flapfsi/sim/simulation.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace flapfsi::sim {

/// Columns of history.csv (documented in docs/user-guide.md) and their values.
std::vector<std::string> history_columns();
std::vector<double> history_values(const StepRecord& r);
std::string history_header();
std::string history_row(const StepRecord& r);
/// Columns of wingtips.csv and their values.
std::vector<std::string> wingtips_columns();
std::vector<double> wingtips_values(const StepRecord& r);
std::string wingtips_header();
std::string wingtips_row(const StepRecord& r);

class OutputDirectory {
 public:
  /// Creates DIR.partial (removing an old DIR.partial); DIR itself is replaced on finish().
  OutputDirectory(std::string dir, bool wingtips);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  void write(const StepRecord& r);
  /// Writes summary.json and case.toml and moves DIR.partial to DIR.
  void finish(const RunSummary& summary, const std::string& resolved_case_toml,
              const std::string& settings_json);
  /// Removes DIR.partial (on errors before a result exists).
  void discard();
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_, partial_;
  std::FILE* history_ = nullptr;
  std::FILE* tips_ = nullptr;
  bool done_ = false;
};

/// `s` as the body of a JSON string: quotes and backslashes escaped, newlines dropped.
std::string json_escape(const std::string& s);

/// Writes the summary as JSON text.
std::string summary_json(const RunSummary& s, const std::string& settings_json);

/// The main settings of a case as a JSON object (for summary.json).
std::string settings_json(const CaseConfig& c);

/// Runs `sim` (built from `c`) writing DIR as the flapfsi command does: the
/// same files, byte for byte, from the C++ API, the command and Python.
RunSummary run_to_directory(Simulation& sim, const CaseConfig& c, const std::string& dir,
                            const std::function<bool(double)>& progress = {},
                            int progress_interval_steps = 50);

}  // namespace flapfsi::sim
