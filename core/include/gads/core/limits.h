#pragma once
/// @file
/// Named upper bounds of config values and request fields: one place for the
/// limits that validators (IsValid) and request checks share. A value beyond
/// one of them is taken for a typo, not a setting.

namespace gads {

/// Largest k of the top-k direction quality (PlannerConfig::k, PlanOptions::k,
/// a frame's k).
inline constexpr int kMaxTopK = 100000;
/// Largest number of planner worker threads (PlannerConfig::num_workers).
inline constexpr int kMaxWorkers = 256;
/// Largest number of distinct grasps a plan returns (PlannerConfig::top_n).
inline constexpr int kMaxTopN = 100;
/// Largest number of alternative directions a plan returns
/// (AlternativesConfig::count).
inline constexpr int kMaxAlternatives = 16;
/// Largest number of theta bins of the normal histogram
/// (NormalHistogramConfig::theta_bins).
inline constexpr int kMaxThetaBins = 3600;
/// Largest number of phi bins of the normal histogram (phi_max / phi_bin_width).
inline constexpr int kMaxPhiBins = 10000;
/// Largest number of EM iterations of a mixture fit (CemConfig::em_iterations,
/// GmmFitConfig::iterations).
inline constexpr int kMaxEmIterations = 10000;

}  // namespace gads
