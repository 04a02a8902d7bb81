#include "core/noise/noise_terms.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/base/distributions.hpp"
#include "core/base/text.hpp"

namespace gyrocal {

namespace {

constexpr int kTerms = kNoiseTermCount;
// σ²(τ) = Σ c_k τ^p_k, c_k = factor_k · A_k².
constexpr double kPowers[kTerms] = {-2, -1, 0, 1, 2};
constexpr double kFactors[kTerms] = {3.0, 1.0, 2 * std::numbers::ln2 / std::numbers::pi, 1.0 / 3.0,
                                     0.5};
const char* const kNames[kTerms] = {"quantization", "white", "bias_instability", "rate_random_walk",
                                    "rate_ramp"};

using Mask = unsigned;  // bit k: term k is in the model
bool has(Mask mask, int k) {
  return (mask >> k) & 1u;
}

// One point as the fit sees it: ln σ̂² less its bias E ln(χ²_ν/ν), and its weight 1/Var.
struct Observation {
  double tau_s, log_avar, weight;
  std::array<double, kTerms> tau_power;  // τ^p_k
};

std::vector<Observation> observations(const std::vector<AllanPoint>& curve) {
  std::vector<Observation> out;
  for (const AllanPoint& p : curve) {
    if (!(p.adev > 0) || !std::isfinite(p.adev) || !(p.edf > 0)) continue;
    const double half = 0.5 * p.edf;
    Observation o{
        p.tau_s, 2 * std::log(p.adev) - (digamma(half) - std::log(half)), 1 / trigamma(half), {}};
    for (int k = 0; k < kTerms; ++k) o.tau_power[k] = std::pow(p.tau_s, kPowers[k]);
    out.push_back(o);
  }
  return out;
}

struct SubsetFit {
  std::array<double, kTerms> c{};  // coefficients, 0 outside the subset
  double objective = std::numeric_limits<double>::infinity();
  bool valid = false;  // every term of the subset matters somewhere on the curve
};

// Each term alone at its scale touches the curve from below at one point: the most it can be.
std::array<double, kTerms> term_scales(const std::vector<Observation>& points) {
  std::array<double, kTerms> scale{};
  for (int k = 0; k < kTerms; ++k) {
    double s = std::numeric_limits<double>::infinity();
    for (const Observation& o : points) s = std::min(s, std::exp(o.log_avar) / o.tau_power[k]);
    scale[k] = s;
  }
  return scale;
}

// Levenberg–Marquardt on θ_k = ln(c_k / scale_k), which keeps every coefficient positive, of
// Σ w (ln σ²_model − y)². `fixed` adds coefficients that are not fitted (a profile's term).
SubsetFit fit_subset(const std::vector<Observation>& points,
                     const std::array<double, kTerms>& scale, Mask mask,
                     const std::array<double, kTerms>& fixed = {}) {
  std::array<int, kTerms> index{};
  int count = 0;
  for (int k = 0; k < kTerms; ++k)
    if (has(mask, k)) index[count++] = k;
  SubsetFit out;
  const auto rows = static_cast<Eigen::Index>(points.size());
  if (count == 0 || rows <= count) return out;
  Eigen::VectorXd theta = Eigen::VectorXd::Constant(count, std::log(0.3));
  // Each fitted term's part of the model at each point, at θ and at a trial step.
  Eigen::MatrixXd share(rows, count), trial_share(rows, count);
  auto evaluate = [&](const Eigen::VectorXd& t, Eigen::VectorXd& residual, Eigen::MatrixXd& share) {
    double f = 0;
    for (Eigen::Index i = 0; i < rows; ++i) {
      const Observation& o = points[static_cast<size_t>(i)];
      double model = 0;
      for (int k = 0; k < kTerms; ++k)
        if (fixed[k] > 0) model += fixed[k] * o.tau_power[k];
      for (int j = 0; j < count; ++j) {
        share(i, j) = scale[index[j]] * std::exp(t[j]) * o.tau_power[index[j]];
        model += share(i, j);
      }
      model = std::max(model, 1e-300);
      share.row(i) /= model;
      residual[i] = std::sqrt(o.weight) * (std::log(model) - o.log_avar);
      f += residual[i] * residual[i];
    }
    return f;
  };
  Eigen::VectorXd residual(rows), trial_residual(rows);
  double f = evaluate(theta, residual, share);
  double lambda = 1e-3;
  for (int iteration = 0; iteration < 300; ++iteration) {
    Eigen::MatrixXd jacobian = share;
    for (Eigen::Index i = 0; i < rows; ++i)
      jacobian.row(i) *= std::sqrt(points[static_cast<size_t>(i)].weight);
    const Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    const Eigen::VectorXd gradient = jacobian.transpose() * residual;
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() += lambda * (normal.diagonal().array() + 1e-12).matrix();
      const Eigen::VectorXd step = damped.ldlt().solve(-gradient);
      // ln-coefficients stay in [−60, ln 10]: below, a term is nothing; above, beyond the curve.
      const Eigen::VectorXd trial = (theta + step).cwiseMax(-60.0).cwiseMin(std::log(10.0));
      const double trial_f = evaluate(trial, trial_residual, trial_share);
      if (trial_f <= f) {
        const double change = f - trial_f;
        theta = trial;
        residual.swap(trial_residual);
        share.swap(trial_share);
        f = trial_f;
        lambda = std::max(lambda / 3, 1e-12);
        improved = true;
        if (change <= 1e-12 * (1 + f) && step.cwiseAbs().maxCoeff() < 1e-6) iteration = 300;
      } else {
        lambda *= 4;
      }
    }
    if (!improved) break;
  }
  out.objective = f;
  out.valid = true;
  out.c = fixed;
  for (int j = 0; j < count; ++j) {
    out.c[index[j]] = scale[index[j]] * std::exp(theta[j]);
    // A term that nowhere makes a thousandth of the model is not in it: the smaller subset
    // says the same with fewer terms.
    if (share.col(j).maxCoeff() < 1e-3) out.valid = false;
  }
  return out;
}

double amplitude(double c, int k) {
  return std::sqrt(std::max(0.0, c) / kFactors[k]);
}

// The shortest taus fall as τ^−1 (ADEV slope −1; −½ is white noise): from m = 1 to m ≈ 4,
// steeper than −¾ and beyond −½ by two standard errors.
bool shows_quantization(const std::vector<AllanPoint>& curve) {
  if (curve.size() < 2 || curve[0].m != 1 || !(curve[0].adev > 0)) return false;
  size_t j = 1;
  while (j + 1 < curve.size() && curve[j].m < 4) ++j;
  const AllanPoint &a = curve[0], &b = curve[j];
  if (!(b.adev > 0)) return false;
  const double span = std::log(b.tau_s / a.tau_s);
  const double slope = std::log(b.adev / a.adev) / span;
  // Var ln σ̂ = ψ'(ν/2)/4.
  const double se = std::sqrt(trigamma(0.5 * a.edf) / 4 + trigamma(0.5 * b.edf) / 4) / span;
  return slope < -0.75 && slope + 2 * se < -0.5;
}

struct Selection {
  Mask mask = 0;
  SubsetFit fit;
  double criterion = std::numeric_limits<double>::infinity();
};

// What a term must lower the objective by to be kept: χ²₁'s 99 % point, so that a term the
// record does not hold is added about once in a hundred (AIC's 2 would add one in six, and
// the correlated points of an overlapping curve make that worse).
constexpr double kPenalty = 6.634897;

Selection select_terms(const std::vector<Observation>& points,
                       const std::array<double, kTerms>& scale, bool quantization) {
  Selection best;
  for (Mask mask = 1; mask < (1u << kTerms); ++mask) {
    if (has(mask, 0) && !quantization) continue;
    const SubsetFit fit = fit_subset(points, scale, mask);
    if (!fit.valid) continue;
    const double criterion = fit.objective + kPenalty * std::popcount(mask);
    if (criterion < best.criterion) best = {mask, fit, criterion};
  }
  return best;
}

NoiseAmplitudes to_amplitudes(const std::array<double, kTerms>& c) {
  return {amplitude(c[0], 0), amplitude(c[1], 1), amplitude(c[2], 2), amplitude(c[3], 3),
          amplitude(c[4], 4)};
}

// The AVAR slope d ln σ²/d ln τ of the model at τ: the noise type each point's edf needs.
double model_slope(const std::array<double, kTerms>& c, double tau) {
  double num = 0, den = 0;
  for (int k = 0; k < kTerms; ++k) {
    const double v = c[k] * std::pow(tau, kPowers[k]);
    num += kPowers[k] * v;
    den += v;
  }
  return den > 0 ? num / den : -1;
}

struct BootstrapSpread {
  std::array<double, kTerms> std{};
  int draws = 0;
  // The objective's mean over the draws against its nominal χ² dof: above 1 by the
  // correlation of overlapping points, which every Δ-objective rule must allow for.
  double dispersion = 1;
};

// Records drawn from `truth` with `samples` samples at `rate_hz`, their curves at the cluster
// sizes `sizes`, fitted with `mask`: the spread of each amplitude.
BootstrapSpread bootstrap(const std::array<double, kTerms>& truth_c, Mask mask, int64_t samples,
                          double rate_hz, const std::vector<int64_t>& sizes, int draws,
                          uint64_t seed) {
  BootstrapSpread out;
  const NoiseAmplitudes truth = to_amplitudes(truth_c);
  std::array<double, kTerms> sum{}, sum2{};
  double objective_sum = 0;
  int points_count = 0;
  for (int d = 0; d < draws; ++d) {
    const std::vector<double> sums = simulate_still_record_sums(
        truth, samples, rate_hz, seed * 1000003u + static_cast<uint64_t>(d));
    std::vector<AllanPoint> curve = overlapping_allan_deviation_of_sums(sums, rate_hz, sizes);
    std::vector<double> slopes;
    for (const AllanPoint& p : curve) slopes.push_back(model_slope(truth_c, p.tau_s));
    assign_edf(curve, static_cast<int64_t>(sums.size()), slopes);
    const std::vector<Observation> points = observations(curve);
    const SubsetFit fit = fit_subset(points, term_scales(points), mask);
    if (fit.objective == std::numeric_limits<double>::infinity()) continue;
    objective_sum += fit.objective;
    points_count = static_cast<int>(points.size());
    for (int k = 0; k < kTerms; ++k) {
      const double a = amplitude(fit.c[k], k);
      sum[k] += a;
      sum2[k] += a * a;
    }
    ++out.draws;
  }
  if (out.draws < 2) return out;
  const auto n = static_cast<double>(out.draws);
  const int dof = points_count - std::popcount(mask);
  if (dof > 0) out.dispersion = std::clamp(objective_sum / n / dof, 1.0, 10.0);
  for (int k = 0; k < kTerms; ++k)
    out.std[k] = std::sqrt(std::max(0.0, (sum2[k] - sum[k] * sum[k] / n) / (n - 1)));
  return out;
}

// The 95 % upper limit of term k, which the selected model leaves out: the coefficient at
// which the profile objective (the others refitted) rises 2.71 (χ²₁ at 90 %, one-sided 95 %)
// times the dispersion above its minimum over c_k ≥ 0.
double upper_limit(const std::vector<Observation>& points, const std::array<double, kTerms>& scale,
                   Mask mask, int k, double dispersion) {
  const SubsetFit free = fit_subset(points, scale, mask | (1u << k));
  const double best_c = std::isfinite(free.objective) ? free.c[k] : 0.0;
  const SubsetFit without = fit_subset(points, scale, mask);
  const double best = std::min(free.objective, without.objective);
  auto profile = [&](double c) {
    std::array<double, kTerms> fixed{};
    fixed[k] = c;
    return fit_subset(points, scale, mask, fixed).objective;
  };
  const double kRise = 2.705543 * dispersion;
  double lo = best_c, hi = std::max(best_c, 1e-6 * scale[k]);
  for (int i = 0; i < 80 && profile(hi) < best + kRise; ++i) hi *= 2;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (profile(mid) < best + kRise ? lo : hi) = mid;
  }
  return hi;
}

struct CoreFit {
  Selection selection;
  std::vector<Observation> points;
  bool quantization_shown = false;
};

Result<CoreFit> select_and_fit(const std::vector<AllanPoint>& curve) {
  CoreFit out;
  out.points = observations(curve);
  if (out.points.size() < 3)
    return bad_input("fewer than three points on the Allan curve: a longer record is needed");
  out.quantization_shown = shows_quantization(curve);
  out.selection = select_terms(out.points, term_scales(out.points), out.quantization_shown);
  if (out.selection.mask == 0) return bad_input("no noise model fits the Allan curve");
  return out;
}

}  // namespace

const char* to_string(NoiseTerm term) {
  return kNames[static_cast<int>(term)];
}

std::vector<NoiseTerm> NoiseTerms::fitted() const {
  std::vector<NoiseTerm> out;
  for (int k = 0; k < kTerms; ++k)
    if (terms[k].fitted) out.push_back(static_cast<NoiseTerm>(k));
  return out;
}

double term_avar(NoiseTerm term, double amplitude, double tau_s) {
  const int k = static_cast<int>(term);
  return kFactors[k] * amplitude * amplitude * std::pow(tau_s, kPowers[k]);
}

double model_avar(const NoiseTerms& terms, double tau_s) {
  double sum = 0;
  for (int k = 0; k < kTerms; ++k)
    if (terms.terms[k].fitted)
      sum += term_avar(static_cast<NoiseTerm>(k), terms.terms[k].value, tau_s);
  return sum;
}

namespace {

// The terms' standard errors by parametric bootstrap of the record behind the curve: the whole
// record when it is short enough; else the long-tau terms from the whole duration at a lower
// rate (d samples averaged) and the short-tau terms (Q, N) from the full rate over a shorter
// record, their spread scaled to the whole record's length (their variance goes as 1/N).
void add_bootstrap_spread(const std::vector<AllanPoint>& curve, const Selection& sel,
                          const NoiseFitOptions& options, NoiseTerms& out) {
  if (options.bootstrap_draws < 2) return;
  // The record behind the curve: n = N + 1 − 2m sums' terms for N samples.
  const AllanPoint& first = curve.front();
  const int64_t samples = first.n + 2 * first.m - 1;
  const double rate_hz = static_cast<double>(first.m) / first.tau_s;
  std::vector<int64_t> sizes;
  for (const AllanPoint& p : curve) sizes.push_back(p.m);
  if (samples <= options.max_bootstrap_samples) {
    const BootstrapSpread spread = bootstrap(sel.fit.c, sel.mask, samples, rate_hz, sizes,
                                             options.bootstrap_draws, options.seed);
    for (int k = 0; k < kTerms; ++k) out.terms[k].std = spread.std[k];
    out.bootstrap_draws = spread.draws;
    out.dispersion = spread.dispersion;
    return;
  }
  int64_t d = 1;
  while (samples / d > options.max_bootstrap_samples) d *= 2;
  std::vector<int64_t> coarse;
  for (int64_t m : sizes)
    if (m % d == 0) coarse.push_back(m / d);
  const BootstrapSpread slow =
      bootstrap(sel.fit.c, sel.mask, samples / d, rate_hz / static_cast<double>(d), coarse,
                options.bootstrap_draws, options.seed);
  const int64_t short_samples = options.max_bootstrap_samples;
  std::vector<int64_t> fine;
  for (int64_t m : sizes)
    if (2 * m < short_samples) fine.push_back(m);
  const BootstrapSpread fast = bootstrap(sel.fit.c, sel.mask, short_samples, rate_hz, fine,
                                         options.bootstrap_draws, options.seed + 1);
  const double shrink =
      std::sqrt(static_cast<double>(short_samples) / static_cast<double>(samples));
  for (int k = 0; k < kTerms; ++k)
    out.terms[k].std =
        k <= static_cast<int>(NoiseTerm::kWhite) ? fast.std[k] * shrink : slow.std[k];
  out.bootstrap_draws = std::min(slow.draws, fast.draws);
  out.dispersion = slow.dispersion;
  out.bootstrap_decimation = d;
}

// The curve's own slopes between neighbouring points, named by the term whose slope is nearest.
std::vector<NoiseTerms::Slope> curve_slopes(const std::vector<AllanPoint>& curve) {
  std::vector<const AllanPoint*> points;
  for (const AllanPoint& p : curve)
    if (p.adev > 0) points.push_back(&p);
  std::vector<NoiseTerms::Slope> slopes;
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const double slope = std::log(points[i + 1]->adev / points[i]->adev) /
                         std::log(points[i + 1]->tau_s / points[i]->tau_s);
    int nearest = 0;
    for (int k = 1; k < kTerms; ++k)
      if (std::abs(slope - kPowers[k] / 2) < std::abs(slope - kPowers[nearest] / 2)) nearest = k;
    slopes.push_back({std::sqrt(points[i]->tau_s * points[i + 1]->tau_s), slope, kNames[nearest]});
  }
  return slopes;
}

}  // namespace

Result<NoiseTerms> fit_noise_terms(const std::vector<AllanPoint>& curve,
                                   const NoiseFitOptions& options) {
  auto core = select_and_fit(curve);
  if (!core) return core.error();
  const Selection& sel = core->selection;
  NoiseTerms out;
  out.quantization_shown = core->quantization_shown;
  for (int k = 0; k < kTerms; ++k) {
    TermEstimate& t = out.terms[k];
    t.fitted = has(sel.mask, k);
    if (t.fitted) t.value = amplitude(sel.fit.c[k], k);
  }
  add_bootstrap_spread(curve, sel, options, out);
  // A term not fitted gets its upper limit instead.
  const std::array<double, kTerms> scale = term_scales(core->points);
  for (int k = 0; k < kTerms; ++k) {
    TermEstimate& t = out.terms[k];
    if (t.fitted) continue;
    t.std = 0;
    t.upper = amplitude(upper_limit(core->points, scale, sel.mask, k, out.dispersion), k);
  }
  out.slopes = curve_slopes(curve);
  out.message = "terms chosen over every subset, each kept only when significant at 1 %";
  if (!out.quantization_shown)
    out.message += " (quantization left out: the curve does not show it)";
  return out;
}

AxisNoise analyse_axis_noise(std::span<const double> sums, double rate_hz,
                             const std::vector<int64_t>& sizes, const NoiseFitOptions& options) {
  AxisNoise out;
  out.curve = overlapping_allan_deviation_of_sums(sums, rate_hz, sizes);
  if (!options.fit_terms) {
    out.terms_note = "not fitted (asked for the Allan deviation alone)";
    return out;
  }
  // A first selection with the curve's own slopes, then every point's edf from the model's
  // slope, then the terms again with those.
  auto first = select_and_fit(out.curve);
  if (first) {
    std::vector<double> slopes;
    for (const AllanPoint& p : out.curve)
      slopes.push_back(model_slope(first->selection.fit.c, p.tau_s));
    assign_confidence_intervals(out.curve, static_cast<int64_t>(sums.size()), slopes);
  }
  auto terms = fit_noise_terms(out.curve, options);
  if (terms)
    out.terms = *terms;
  else
    out.terms_note = terms.error().message;
  return out;
}

std::optional<double> common_rate_random_walk(std::span<const AxisNoise> axes,
                                              std::string* why_not) {
  static constexpr const char* kAxis[] = {"x", "y", "z"};
  double sum_sq = 0;
  for (size_t a = 0; a < axes.size(); ++a) {
    const std::optional<NoiseTerms>& t = axes[a].terms;
    if (!t || !(*t)[NoiseTerm::kRateRandomWalk].fitted) {
      if (why_not)
        *why_not = strf("the %s axis's record does not determine its rate random walk",
                        a < 3 ? kAxis[a] : "?");
      return std::nullopt;
    }
    const double k = (*t)[NoiseTerm::kRateRandomWalk].value;
    sum_sq += k * k;
  }
  if (axes.empty()) return std::nullopt;
  return std::sqrt(sum_sq / static_cast<double>(axes.size()));
}

std::string short_record_warning(double duration_s) {
  if (duration_s >= kNoiseFitRecordS) return "";
  return strf(
      "lasts %.2g h; noise-model fits (bias instability, rate random walk) usually want "
      "%.0f h or more",
      duration_s / 3600, kNoiseFitRecordS / 3600);
}

}  // namespace gyrocal
