// Run outputs in a folder: history.csv, wingtips.csv, summary.json and the
// resolved case. Files are written into DIR.partial and the folder is renamed
// to DIR only at the end, so a failed or bad run never leaves anything that
// looks like a result; a diverged run keeps its history up to the last good
// step in DIR with status "diverged" in summary.json.
#pragma once

#include "flapfsi/sim/simulation.hpp"

#include <cstdio>
#include <string>

namespace flapfsi::sim {

/// Header of history.csv (documented in docs/user-guide.md).
std::string history_header();
std::string history_row(const StepRecord& r);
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

/// Writes the summary as JSON text.
std::string summary_json(const RunSummary& s, const std::string& settings_json);

}  // namespace flapfsi::sim
