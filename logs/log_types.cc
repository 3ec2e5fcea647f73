#include "logs/log_types.h"

namespace roost::logs {

SnapshotRecord ToRecord(const GraphSnapshot& g, uint64_t state_digest) {
  SnapshotRecord r;
  r.next_tick = g.next_tick;
  for (const auto& m : g.module_states) r.module_states.push_back(Blob{m});
  for (const auto& c : g.channel_values) r.channel_values.push_back(Blob{c});
  r.channel_seqs = g.channel_seqs;
  r.channel_last_write_ticks = g.channel_last_write_ticks;
  r.state_digest = state_digest;
  r.let_release_ticks = g.let_release_ticks;
  r.let_publish_ticks = g.let_publish_ticks;
  r.let_published_seqs = g.let_published_seqs;
  r.let_deferred = g.let_deferred;
  return r;
}

GraphSnapshot ToGraphSnapshot(const SnapshotRecord& r) {
  GraphSnapshot g;
  g.next_tick = r.next_tick;
  for (const auto& b : r.module_states) g.module_states.push_back(b.bytes);
  for (const auto& b : r.channel_values) g.channel_values.push_back(b.bytes);
  g.channel_seqs = r.channel_seqs;
  g.channel_last_write_ticks = r.channel_last_write_ticks;
  g.let_release_ticks = r.let_release_ticks;
  g.let_publish_ticks = r.let_publish_ticks;
  g.let_published_seqs = r.let_published_seqs;
  g.let_deferred = r.let_deferred;
  return g;
}

}  // namespace roost::logs
