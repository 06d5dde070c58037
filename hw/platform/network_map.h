#pragma once
// `render --arch ... --network-svg FILE.svg`: the machine's ray network drawn as its grid,
// for the whole frame: where the load and the traffic were.
//   - each worker a square, its router transputers beside it as circles (the row router
//     below it on the row ring, the column router to its right on the column ring, a
//     single router on the diagonal), filled by the transputer's CPU busy share of the
//     frame (both priorities);
//   - each grid link two lines, one per direction, each on the right of its direction
//     of travel (as traffic keeps right), coloured by that wire's utilisation over the
//     frame (the time it carried data, acks, FCTs or EOPs: the stats' links.each[]);
//     a torus's wrap-around links leave the grid at one edge and come back in at the
//     other;
//   - beside each worker, when the LBU moved work, an orange bar for the rays it gave and
//     a green one for those it took, to one scale (the --timeline-svg marks' colours);
//   - hovering over a transputer or a link shows its name and figures (SVG <title>; a
//     worker's ray work and its LBU transfers too).
// Shares are of simulated_seconds, on the colour scale of the timeline's heat maps
// (platform/svg_style.h).  The LBU crossbar's and the display switch's paths change
// during the frame and are not drawn (their traffic: the stats' messages.lbu_* and
// messages.display_*); with network = switched there are no grid links, only workers.
#include <string>

#include "platform/config.h"
#include "platform/machine.h"

namespace transray::hw::platform {

std::string network_svg(const Config& config, const MachineReport& report, const std::string& title);

}  // namespace transray::hw::platform
