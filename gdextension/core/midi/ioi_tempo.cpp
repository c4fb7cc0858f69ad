#include "core/midi/ioi_tempo.h"

#include "core/math/gaussian.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace cadenza::midi {

namespace {

constexpr size_t fewest_onsets = 3;
constexpr int max_beats_per_interval = 4;
constexpr int neighbours = 4; // each onset pairs with this many before it
// An interval further than this many sigmas from a whole number of beats is not explained; the
// refined period is the mean beat of those within `refine_sigmas`.
constexpr double fit_sigmas = 3.0, refine_sigmas = 2.0;
constexpr double candidate_step_bpm = 1.0;
// The evidence is full from this many intervals between consecutive onsets (7 onsets) on.
constexpr double full_evidence_intervals = 6.0;

struct Interval {
	double length, weight;
};

// Every onset's intervals to the up to `neighbours` before it, no longer than `max_beats_per_interval`
// beats at the slowest tempo; an interval's weight falls with its age, so the estimate follows a
// player who speeds up or slows down.
class Intervals {
public:
	Intervals(std::span<const double> onset_times, const IoiTempoConfig &config) {
		const size_t count = onset_times.size();
		const double longest = max_beats_per_interval * seconds_per_minute / config.min_bpm;
		const double newest = onset_times[count - 1];
		for (size_t i = 1; i < count; ++i) {
			const double recency = std::exp(-(newest - onset_times[i]) / config.recency_seconds);
			for (size_t j = i; j-- > 0 && j + neighbours >= i;) {
				const double interval = onset_times[i] - onset_times[j];
				if (interval > 0.0 && interval <= longest) {
					items_[count_++] = {interval, recency};
				}
			}
		}
	}
	std::span<const Interval> all() const { return {items_.data(), count_}; }

private:
	std::array<Interval, max_tempo_onsets * neighbours> items_;
	size_t count_ = 0;
};

// How well `period` explains an interval: the beats it spans and its relative timing error (1 when
// it spans none).
struct Fit {
	int beats;
	double error;
};

Fit fit(double interval, double period) {
	const int beats = static_cast<int>(std::lround(interval / period));
	return {beats, beats >= 1 ? (interval / beats - period) / period : 1.0};
}

bool spans_beats(const Fit &f) {
	return f.beats >= 1 && f.beats <= max_beats_per_interval;
}

// The intervals' weight that `period` explains: an interval of m beats counts 1/m times the Gaussian
// of its timing error, so a period explaining the intervals directly beats its own halves, which
// explain them too at twice the m.
double score(std::span<const Interval> intervals, double period, double sigma) {
	double total = 0.0;
	for (const Interval &interval : intervals) {
		const Fit f = fit(interval.length, period);
		if (spans_beats(f) && std::fabs(f.error) < fit_sigmas * sigma) {
			total += interval.weight * gaussian(f.error / sigma) / f.beats;
		}
	}
	return total;
}

// How well `period` explains an interval shorter than it as an even division of the beat (halves,
// thirds or quarters: the eighths, triplets and sixteenths a beat is played in): the Gaussian weight
// of its relative timing error against the nearest such division, 0 when it is none of them.
double subdivision_fit(double interval, double period, double sigma) {
	double best = 0.0;
	for (int divisions = 2; divisions <= max_beats_per_interval; ++divisions) {
		const double step = period / divisions;
		const long steps = std::lround(interval / step);
		if (steps >= 1 && steps < divisions) {
			const double error = (interval - static_cast<double>(steps) * step) / (static_cast<double>(steps) * step);
			if (std::fabs(error) < fit_sigmas * sigma) {
				best = std::max(best, gaussian(error / sigma));
			}
		}
	}
	return best;
}

struct Candidate {
	double bpm = 0.0, score = 0.0;
};

// The candidate tempo, in whole BPM, that best explains the intervals under the prior.
Candidate best_candidate(std::span<const Interval> intervals, const IoiTempoConfig &config) {
	Candidate best;
	for (double bpm = config.min_bpm; bpm <= config.max_bpm; bpm += candidate_step_bpm) {
		const double octaves = std::log2(bpm / config.prior_centre_bpm) / config.prior_octaves;
		const double weighted = score(intervals, seconds_per_minute / bpm, config.timing_sigma) * gaussian(octaves);
		if (weighted > best.score) {
			best = {bpm, weighted};
		}
	}
	return best;
}

// The weighted mean beat length of the intervals `period` explains closely, so a steady pulse
// gives its tempo exactly.
double refined_period(std::span<const Interval> intervals, double period, double sigma) {
	double sum_weights = 0.0, sum_periods = 0.0;
	for (const Interval &interval : intervals) {
		const Fit f = fit(interval.length, period);
		if (spans_beats(f) && std::fabs(f.error) < refine_sigmas * sigma) {
			sum_weights += interval.weight / f.beats;
			sum_periods += interval.weight * interval.length / (f.beats * f.beats);
		}
	}
	return sum_weights > 0.0 ? sum_periods / sum_weights : period;
}

// The share of the intervals' weight `period` explains. Intervals within a beat count as explained
// where they divide it evenly: a run of sixteenths states its beat as surely as quarter notes do.
double explained_share(std::span<const Interval> intervals, double period, double sigma) {
	double possible = 0.0, within_beats = 0.0;
	for (const Interval &interval : intervals) {
		const Fit f = fit(interval.length, period);
		if (f.beats <= max_beats_per_interval) {
			possible += interval.weight / std::max(1, f.beats);
		}
		if (interval.length < period * (1.0 - fit_sigmas * sigma)) {
			within_beats += interval.weight * subdivision_fit(interval.length, period, sigma);
		}
	}
	return possible > 0.0 ? std::min(1.0, (score(intervals, period, sigma) + within_beats) / possible) : 0.0;
}

} // namespace

TempoEstimate estimate_tempo(std::span<const double> onset_times, const IoiTempoConfig &config) {
	const size_t count = std::min(onset_times.size(), max_tempo_onsets);
	if (count < fewest_onsets) {
		return {};
	}
	const Intervals intervals(onset_times.last(count), config);
	const Candidate best = best_candidate(intervals.all(), config);
	if (best.score <= 0.0) {
		return {};
	}
	const double period = refined_period(intervals.all(), seconds_per_minute / best.bpm, config.timing_sigma);
	const double evidence = std::min(1.0, static_cast<double>(count - 1) / full_evidence_intervals);
	return {seconds_per_minute / period, explained_share(intervals.all(), period, config.timing_sigma) * evidence};
}

} // namespace cadenza::midi
