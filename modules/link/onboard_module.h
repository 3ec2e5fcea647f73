// link.onboard — a driver in the world graph (like io.home_store): the vehicle's end of the
// payload link (issue 10).
//   - Each thermal image from the payload camera is stored in the onboard SQLite store with the
//     metadata of the stack's trigger (sortie, waypoint, pose): the stack's `payload_trigger`
//     sink, so a replay never stores anything again.
//   - While the stack reports it landed (its `status` sink: charging, paused, alert or done),
//     every downlink_period_s it downlinks the pending records to the base station and takes
//     the base's commands.
//   - Commands enter the stack's input boundary (`input.command`) as io::Command with
//     authenticated = true (the link verified them), merged with the scenario's own commands,
//     so a flight with link traffic replays bit-exactly with no base station running.
// The downlink blocks the world's step while it runs: at most session_deadline_ms (10 s) in
// all, however the peer trickles its bytes (each silence ends it after timeout_ms). In
// simulation the world's time stands still meanwhile. Moving it onto an I/O worker of the
// runtime, with its results entering at recorded ticks, is the next step (issue 17). On a vehicle the same session runs as `roost link downlink`.
#pragma once

#include "runtime/module.h"

namespace roost::link {

void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::link
