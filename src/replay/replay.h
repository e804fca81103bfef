// skyprune view: a run folder as one self-contained web page (replay.html: three.js, the run's
// meshes at their poses, plots and events synced to a time slider) and as an animated glTF 2.0
// binary (replay.glb). docs/reference.md, "skyprune view".
#pragma once

#include "replay/run_folder.h"

#include <filesystem>
#include <string>
#include <vector>

namespace skyprune::replay {

/// A moment worth marking on the timeline.
struct ReplayEvent {
  double t_s;
  std::string kind;   ///< phase | contact | separation | snap | failure | impact | target | line
  std::string label;
};

/// The run's events from its summary (phases, the cut's contact, separation or snap and failure,
/// the piece's strike, each job target's arrival, cut and end, the line's clearance entered, the
/// robot's contacts) and from its telemetry (impacts: the blade slowed by more than
/// kImpactDrop_radps between two rows while out of the wood), in time order.
std::vector<ReplayEvent> replayEvents(const RunFolder& run);
inline constexpr double kImpactDrop_radps = 20.0;

/// The rows the page's plots keep: every row up to this many, else every k-th.
inline constexpr std::size_t kPagePlotRows = 3000;

/// Writes the page (via a temporary name and a rename). Throws std::runtime_error on I/O failure.
void writeReplayPage(const RunFolder& run, const std::filesystem::path& out);

/// Writes the glTF 2.0 binary: one node per body track (its meshes as children) and per
/// propeller, one animation with a translation and a rotation channel per body and a rotation
/// channel per propeller, sampled at the poses file's frames; a body outside its track is scaled to
/// zero. Throws std::runtime_error on I/O failure.
void writeReplayGlb(const RunFolder& run, const std::filesystem::path& out);

/// Base64 (RFC 4648, with padding).
std::string base64(const void* data, std::size_t bytes);

}  // namespace skyprune::replay
