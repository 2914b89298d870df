#pragma once
// The range of every numeric command-line value of `softgrasp`, in one
// table (main.cpp attaches each to its option; solve checks the forces of
// --load with kForce). The bounds and why (docs/reliability.md, "Command
// line", lists them too):
//  - counts of work (load steps, closed-loop steps, refinements, trials)
//    stop where one more order of magnitude would run for hours or days:
//    they are typos, not experiments;
//  - times: a reply is waited for up to an hour, a monitor or a bench runs
//    up to a week; 0 means "none" where the help says so;
//  - physical values: a force beyond 10 kN or a step beyond 10 cm is far
//    outside soft-tissue manipulation (the liver is 0.2 m across, the cell's
//    grasp-force bound 5 N); the world's stiffness factor spans the model
//    mismatches a study needs (two decades either way), not 1e-300;
//  - the DDS domain id: what softgraspd accepts for dds.domain_id (the cell
//    config loader), since a tool on another domain reaches no daemon. The
//    DDSI port mapping (7400 + 250 * domain + 11 + 2 * participant index <=
//    65535) ends at 232; Cyclone takes 0xffffffff as "the configuration's
//    domain" (DDS_DOMAIN_DEFAULT), which is why it must be refused, not
//    passed on.
//  - arms: the DDS topics and the cell carry at most messages::kMaxArms.

#include <cstdint>

#include "option_range.hpp"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::cli::ranges {

inline constexpr Range<int> kLoadSteps{"a count of load steps (0: the solver's default)", 0, 1000};
inline constexpr Range<double> kForce{"a force component in N", -1e4, 1e4};
inline constexpr Range<double> kForceBound{"a force bound in N (0: none)", 0.0, 1e4};
inline constexpr Range<double> kWorldStiffness{"a factor on the scene's Young's modulus", 0.01, 100.0};
inline constexpr Range<int> kMaxSteps{"a count of closed-loop steps", 1, 10000};
inline constexpr Range<double> kStepBound{"a length in m (0: a quarter of the mean edge length)", 0.0, 0.1};
inline constexpr Range<int> kArms{"a count of arms", 1, static_cast<int>(messages::kMaxArms)};
inline constexpr Range<int> kRefine{"a count of ranking entries (0: off)", 0, 1000};
inline constexpr Range<int> kTop{"a count of ranking entries", 1, 10000};
inline constexpr Range<int> kTrials{"a count of targets", 1, 10000};
inline constexpr Range<int> kDualTrials{"a count of targets (0: as --trials)", 0, 10000};
inline constexpr Range<int> kFirstTrial{"a target index", 0, 1'000'000};
inline constexpr Range<std::uint64_t> kSeed{"a seed", 0, UINT64_MAX};
inline constexpr Range<double> kLongRun{"a number of seconds (0: none)", 0.0, 7 * 24 * 3600.0};
inline constexpr Range<double> kFeatureMotion{"a fraction of the bounding-box diagonal (0: no bound)", 0.0,
                                              1.0};
inline constexpr Range<int> kViews{"a count of views (0: until Ctrl-C)", 0, 1'000'000};
inline constexpr Range<double> kReplyTimeout{"a number of seconds", 0.0, 3600.0, Ends::kOpenLow};
inline constexpr Range<std::uint32_t> kDomain{"a DDS domain id", 0, 230};

}  // namespace softgrasp::cli::ranges
