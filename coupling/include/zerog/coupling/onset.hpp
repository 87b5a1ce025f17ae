#pragma once
// The particle onset as an amplitude curve: the pattern amplitudes A(alpha_w) of one case
// along alpha_w (each point a replicated run, spread over MPI ranks, resumable), and a fit
// of the two forms that tell a flow driven directly by the sidewall loss from a bifurcation
// (docs/onset.md):
//   thresholdless  A = c (1 - alpha_w^2)^beta                       (beta free, > 0)
//   bifurcation    A = c (alpha_w^th - alpha_w)^(1/2) below alpha_w^th, 0 above
// and, to ask whether a threshold is needed at all whatever the onset exponent,
//   power-law threshold  A = c (alpha_w^th - alpha_w)^gamma  (gamma free; alpha_w^th = 1 is
//                        the thresholdless case near alpha_w = 1)
// all weighted by the measured error bars, over the points with alpha_w >= fit_min.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "zerog/core/case.hpp"

namespace zerog::coupling {

struct AmplitudeData {
  std::vector<double> alpha_w, value, error;  ///< error > 0
};

struct FormFit {
  std::string form;           ///< "thresholdless", "bifurcation" or "power-law threshold"
  double c = 0;               ///< prefactor
  double shape = 0;           ///< beta (thresholdless) or alpha_w^th (the others)
  double exponent = 0;        ///< gamma (power-law threshold)
  double shape_low = 0, shape_high = 0;  ///< where chi^2 rises by at most 4 above its minimum
  double chi2 = 0;
  int dof = 0;
  double p_value = 0;         ///< of chi^2 with dof degrees of freedom
};

FormFit fit_thresholdless(const AmplitudeData& data);
FormFit fit_bifurcation(const AmplitudeData& data);
/// Needs 4 points; shape_low/high: the alpha_w^th interval with gamma profiled out.
FormFit fit_power_threshold(const AmplitudeData& data);

struct FormVerdict {
  std::string verdict;  ///< "threshold", "no threshold" or "undecided"
  std::string reason;
};

/// Which the data support. Every verdict but "undecided" needs a flow: some amplitude of the
/// fit range above 3 error bars. Then
/// - "threshold": the power-law threshold fits (p >= 0.01) and its alpha_w^th interval lies
///   below 1: the points near alpha_w = 1 are consistent with A = 0 whatever the onset
///   exponent (the reason says whether the square-root bifurcation fits too);
/// - "no threshold": that interval reaches 1 and the thresholdless form fits (p >= 0.01,
///   beta inside its range 0.05 to 5);
/// - "undecided" otherwise, with the reason.
FormVerdict choose_form(const AmplitudeData& data, const FormFit& thresholdless, const FormFit& bifurcation,
                        const FormFit& power);

/// The fits and the verdict for the points of `data` with alpha_w >= fit_min, as JSON
/// ({points, thresholdless, bifurcation, power_threshold, verdict, reason}; with fewer than 4
/// such points, verdict "undecided").
nlohmann::json fit_amplitude_curve(const AmplitudeData& data, double fit_min);

/// A fitted form's amplitude at alpha_w.
double form_value(const FormFit& fit, double alpha_w);

/// Where one more replica helps the verdict most (the adaptive onset): the point of the fit
/// range (alpha_w >= fit_min) where the thresholdless and the power-law threshold fits differ
/// most in units of that point's error, divided by its replicas: a replica more shrinks the
/// point's variance by K / (K + 1), so it adds about (f_t - f_p)^2 / (sigma^2 K) to the chi^2
/// that tells the forms apart (the T-optimal design for discriminating two models, Atkinson
/// & Fedorov, Biometrika 62, 57 (1975)). With fewer than 4 points in the fit range (no
/// power-law fit), the point whose variance a replica reduces most. `replicas` is per point
/// of `curve`. Returns the index into curve, and the gain of each point in `gains`.
std::size_t most_discriminating_point(const AmplitudeData& curve, const std::vector<int>& replicas, double fit_min,
                                      std::vector<double>* gains = nullptr);

/// The adaptive onset's goal: the amplitude's error at `alpha_w` at most `fraction` of it.
struct AdaptiveTarget {
  double alpha_w = 0.7;
  double fraction = 0.1;
};

/// Whether the curve meets the target (its point at target.alpha_w has error <= fraction |A|).
bool target_met(const AmplitudeData& curve, const AdaptiveTarget& target);

/// The points (indices into curve) to give the next `count` replicas, one each: the target's
/// point first while the target is unmet, then the most discriminating points
/// (most_discriminating_point), each chosen as if the ones before had been added.
std::vector<std::size_t> next_replicas(const AmplitudeData& curve, std::vector<int> replicas, double fit_min,
                                       const AdaptiveTarget& target, int count);

/// P(chi^2_dof > chi2), the regularised upper incomplete gamma function Q(dof/2, chi2/2).
double chi2_survival(double chi2, int dof);

struct OnsetPlan {
  std::string case_file;
  std::vector<Override> overrides;
  std::vector<double> alpha_w;  ///< distinct, in [0, 1]
  int replicas = 2;
  double fit_min = 0.7;         ///< the fits use the points with alpha_w >= fit_min
  std::vector<int> replicas_at;  ///< replicas per point of alpha_w (the adaptive onset); empty: `replicas` at each
  int replicas_of(std::size_t point) const { return replicas_at.empty() ? replicas : replicas_at.at(point); }
};

/// The case of the point at alpha_w.
Case onset_point_case(const OnsetPlan& plan, double alpha_w);
std::filesystem::path onset_point_folder(const std::filesystem::path& out, double alpha_w);

/// Makes `out` hold only points of this plan, before any runs (on one rank): a point folder
/// made for another case (its record, summary, failure or replicas against the point's
/// resolved case) is refused with InputError naming the points and what differs or, with
/// `rerun_changed`, cleared; a point combined from another number of replicas is recombined.
/// Then each point folder gets its record (point.json).
void reconcile_onset_points(const OnsetPlan& plan, const std::filesystem::path& out, bool rerun_changed);

/// Runs this rank's share of every point's replicas (replica r of point k on rank
/// (k * replicas + r) % ranks); finished replicas are kept, killed ones resume, and a damaged
/// checkpoint restarts this rank's unfinished replicas of that point (with a message).
void run_onset_points(const OnsetPlan& plan, const std::filesystem::path& out, bool overwrite, int rank, int ranks,
                      bool progress);

/// Combines each point's replicas, fits both forms for each pattern and writes
/// out/onset.json and out/onset.md; returns the JSON.
nlohmann::json aggregate_onset(const OnsetPlan& plan, const std::filesystem::path& out);

}  // namespace zerog::coupling
