#include "core/features/beat_clock.h"

#include <algorithm>
#include <cmath>

namespace cadenza::features {

namespace {
// How quickly the clock closes a phase gap: about a third of it per beat at 120 BPM.
constexpr double pull_seconds = 0.6;
// The most it speeds up or slows down to do so, as a share of the tempo: bounded nod speed.
constexpr double max_pull = 0.15;
// The clock's speed follows a new target over about this long, so it never changes abruptly.
constexpr double speed_seconds = 0.1;
// A heard beat this far (in beats) from the grid's prediction starts a new grid: the tempo changed.
constexpr double regrid_error = 0.3;
// A gap longer than this many beats without a detected beat starts a new grid too.
constexpr int max_missed = 4;

double wrap_half(double x) {
	return x - std::round(x);
}
} // namespace

double BeatClock::phase() const {
	return beats_ - std::floor(beats_);
}

void BeatClock::hear_beat(double when, double tempo_period) {
	const double period = period_ > 0.0 ? period_ : tempo_period;
	if (heard_count_ > 0) {
		const HeardBeat &last = heard_[static_cast<size_t>(heard_count_ - 1)];
		const double steps = (when - last.time) / period;
		const double whole = std::round(steps);
		if (whole < 1.0) {
			return; // a second report of the same beat
		}
		if (whole > max_missed || std::abs(steps - whole) > regrid_error ||
				std::abs(period - tempo_period) > 0.2 * tempo_period) {
			heard_count_ = 0;
		} else {
			if (heard_count_ == history) {
				std::move(heard_.begin() + 1, heard_.end(), heard_.begin());
				--heard_count_;
			}
			heard_[static_cast<size_t>(heard_count_++)] = {when, last.number + static_cast<int>(whole)};
			fit_grid();
			return;
		}
	}
	heard_[0] = {when, 0};
	heard_count_ = 1;
	period_ = tempo_period;
	anchor_ = when;
}

void BeatClock::fit_grid() {
	// Least squares of time against beat number.
	double mean_n = 0.0, mean_t = 0.0;
	for (int i = 0; i < heard_count_; ++i) {
		mean_n += heard_[static_cast<size_t>(i)].number;
		mean_t += heard_[static_cast<size_t>(i)].time;
	}
	mean_n /= heard_count_;
	mean_t /= heard_count_;
	double covariance = 0.0, variance = 0.0;
	for (int i = 0; i < heard_count_; ++i) {
		const double dn = heard_[static_cast<size_t>(i)].number - mean_n;
		covariance += dn * (heard_[static_cast<size_t>(i)].time - mean_t);
		variance += dn * dn;
	}
	period_ = covariance / variance;
	anchor_ = mean_t - period_ * mean_n + period_ * heard_[0].number;
}

void BeatClock::update(double dt, double tempo_bpm, std::optional<double> beat_seconds_ago) {
	// Run at the speed set on the previous call up to now, then take in what was heard.
	if (started_) {
		time_ += dt;
		beats_ += rate_ * dt;
	}
	started_ = true;
	if (!(tempo_bpm > 0.0)) {
		rate_ = 0.0;
		heard_count_ = 0;
		period_ = 0.0;
		return;
	}
	const double tempo_period = 60.0 / tempo_bpm;
	if (beat_seconds_ago) {
		const bool first = period_ <= 0.0;
		hear_beat(time_ - *beat_seconds_ago, tempo_period);
		if (first) {
			beats_ = (time_ - anchor_) / period_;
		}
	}
	if (period_ <= 0.0) {
		return;
	}
	const double error = wrap_half((time_ - anchor_) / period_ - beats_);
	const double pull = std::clamp(error * period_ / pull_seconds, -max_pull, max_pull);
	const double target = (1.0 + pull) / period_;
	rate_ = rate_ > 0.0 ? rate_ + (target - rate_) * (1.0 - std::exp(-dt / speed_seconds)) : target;
}

} // namespace cadenza::features
