// What --check (the peer_agreement ctest) accepts: per workload, the agreement the difference
// classes of docs/arithmetic.md ("The peer agreement") explain, each bound named by its class.
#pragma once

#include <string>
#include <vector>

#include "bench/peer/agreement.hpp"
#include "bench/peer/workloads.hpp"

namespace onyx::peer {

// The failures: empty when every difference is one the classes allow.
std::vector<std::string> check_agreement(const Workload& w, const Buffers& onyx, const Buffers& mesa,
                                         const Agreement& g);

}  // namespace onyx::peer
