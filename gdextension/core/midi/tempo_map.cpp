#include "core/midi/tempo_map.h"

#include <algorithm>
#include <cmath>

namespace cadenza::midi {

namespace {

bool valid(const TempoChange &tempo) {
	return tempo.tick >= 0 && tempo.microseconds_per_quarter > 0 && tempo.microseconds_per_quarter <= 0xFFFFFF;
}

bool valid(const TimeSignature &meter) {
	const int d = meter.denominator;
	return meter.tick >= 0 && meter.numerator > 0 && d >= 1 && d <= 64 && (d & (d - 1)) == 0;
}

// Sorted by tick, the last of equal ticks kept, invalid entries dropped, and `fallback` at tick 0
// when nothing starts there.
template <typename T> std::vector<T> one_per_tick(std::vector<T> entries, T fallback) {
	std::erase_if(entries, [](const T &entry) { return !valid(entry); });
	std::stable_sort(entries.begin(), entries.end(), [](const T &a, const T &b) { return a.tick < b.tick; });
	std::vector<T> kept;
	kept.reserve(entries.size() + 1);
	if (entries.empty() || entries.front().tick != 0) {
		kept.push_back(fallback);
	}
	for (const T &entry : entries) {
		if (!kept.empty() && kept.back().tick == entry.tick) {
			kept.back() = entry;
		} else {
			kept.push_back(entry);
		}
	}
	return kept;
}

} // namespace

TempoMap::TempoMap(int ticks_per_quarter, std::vector<TempoChange> tempos, std::vector<TimeSignature> meters) :
		TempoMap(false, 0.0, ticks_per_quarter, std::move(tempos), std::move(meters)) {}

TempoMap TempoMap::timecode(int frames_per_second, int ticks_per_frame, std::vector<TempoChange> tempos,
		std::vector<TimeSignature> meters) {
	// 29 stands for 29.97 frames a second (30 drop-frame); ticks still run at a constant rate.
	const double rate = frames_per_second == 29 ? 30000.0 / 1001.0 : std::max(1, frames_per_second);
	return TempoMap(true, rate * std::max(1, ticks_per_frame), 1, std::move(tempos), std::move(meters));
}

TempoMap::TempoMap(bool timecode, double timecode_ticks_per_second, int ticks_per_quarter,
		std::vector<TempoChange> tempos, std::vector<TimeSignature> meters) :
		timecode_(timecode) {
	ticks_per_quarter = std::clamp(ticks_per_quarter, 1, 32767);
	tempos_ = one_per_tick(std::move(tempos), TempoChange{});
	meters_ = one_per_tick(std::move(meters), TimeSignature{});

	tempo_segments_.reserve(tempos_.size());
	for (TempoChange &tempo : tempos_) {
		const double microseconds = tempo.microseconds_per_quarter;
		TempoSegment segment{tempo.tick, 0.0, 0.0, 0.0, 0.0, 0.0};
		if (timecode_) {
			segment.seconds_scale = 1.0;
			segment.quarters_scale = 1e6 / microseconds;
			segment.tick_divisor = timecode_ticks_per_second;
		} else {
			segment.seconds_scale = microseconds;
			segment.quarters_scale = 1e6;
			segment.tick_divisor = ticks_per_quarter * 1e6;
		}
		if (!tempo_segments_.empty()) {
			const TempoSegment &previous = tempo_segments_.back();
			const double ticks = static_cast<double>(tempo.tick - previous.tick);
			segment.seconds = previous.seconds + ticks * previous.seconds_scale / previous.tick_divisor;
			segment.quarters = previous.quarters + ticks * previous.quarters_scale / previous.tick_divisor;
		}
		tempo.seconds = segment.seconds;
		tempo_segments_.push_back(segment);
	}

	meter_segments_.reserve(meters_.size());
	for (TimeSignature &meter : meters_) {
		meter.seconds = seconds_at_tick(meter.tick);
		MeterSegment segment{quarters_at_tick(meter.tick), 0.0, meter.quarters_per_beat()};
		if (!meter_segments_.empty()) {
			const MeterSegment &previous = meter_segments_.back();
			// A new time signature starts a bar: the beat count moves up to the next integer. The
			// tolerance keeps a change exactly on a beat from skipping one to rounding.
			const double reached = previous.beats + (segment.quarters - previous.quarters) / previous.quarters_per_beat;
			segment.beats = std::ceil(reached - 1e-9);
		}
		meter_segments_.push_back(segment);
	}
}

const TempoMap::TempoSegment &TempoMap::segment_at_tick(int64_t tick) const {
	auto after = std::upper_bound(tempo_segments_.begin(), tempo_segments_.end(), tick,
			[](int64_t t, const TempoSegment &segment) { return t < segment.tick; });
	return after == tempo_segments_.begin() ? tempo_segments_.front() : *(after - 1);
}

double TempoMap::seconds_at_tick(int64_t tick) const {
	const TempoSegment &segment = segment_at_tick(tick);
	return segment.seconds + static_cast<double>(tick - segment.tick) * segment.seconds_scale / segment.tick_divisor;
}

double TempoMap::quarters_at_tick(int64_t tick) const {
	const TempoSegment &segment = segment_at_tick(tick);
	return segment.quarters + static_cast<double>(tick - segment.tick) * segment.quarters_scale / segment.tick_divisor;
}

const TempoMap::TempoSegment &TempoMap::segment_at_seconds(double seconds) const {
	auto after = std::upper_bound(tempo_segments_.begin(), tempo_segments_.end(), seconds,
			[](double s, const TempoSegment &segment) { return s < segment.seconds; });
	return after == tempo_segments_.begin() ? tempo_segments_.front() : *(after - 1);
}

double TempoMap::quarters_at_seconds(double seconds) const {
	const TempoSegment &segment = segment_at_seconds(seconds);
	const double ticks = (seconds - segment.seconds) * segment.tick_divisor / segment.seconds_scale;
	return segment.quarters + ticks * segment.quarters_scale / segment.tick_divisor;
}

double TempoMap::seconds_at_quarters(double quarters) const {
	auto after = std::upper_bound(tempo_segments_.begin(), tempo_segments_.end(), quarters,
			[](double q, const TempoSegment &segment) { return q < segment.quarters; });
	const TempoSegment &segment = after == tempo_segments_.begin() ? tempo_segments_.front() : *(after - 1);
	const double ticks = (quarters - segment.quarters) * segment.tick_divisor / segment.quarters_scale;
	return segment.seconds + ticks * segment.seconds_scale / segment.tick_divisor;
}

double TempoMap::beats_at_seconds(double seconds) const {
	const double quarters = quarters_at_seconds(seconds);
	auto after = std::upper_bound(meter_segments_.begin(), meter_segments_.end(), quarters,
			[](double q, const MeterSegment &segment) { return q < segment.quarters; });
	const MeterSegment &segment = after == meter_segments_.begin() ? meter_segments_.front() : *(after - 1);
	return segment.beats + (quarters - segment.quarters) / segment.quarters_per_beat;
}

double TempoMap::seconds_at_beat(double beat) const {
	auto after = std::upper_bound(meter_segments_.begin(), meter_segments_.end(), beat,
			[](double b, const MeterSegment &segment) { return b < segment.beats; });
	const MeterSegment &segment = after == meter_segments_.begin() ? meter_segments_.front() : *(after - 1);
	return seconds_at_quarters(segment.quarters + (beat - segment.beats) * segment.quarters_per_beat);
}

double TempoMap::beats_per_minute_at(double seconds) const {
	const TempoSegment &segment = segment_at_seconds(seconds);
	const double quarters_per_second = segment.quarters_scale / segment.seconds_scale;
	return 60.0 * quarters_per_second / time_signature_at(seconds).quarters_per_beat();
}

const TimeSignature &TempoMap::time_signature_at(double seconds) const {
	auto after = std::upper_bound(meters_.begin(), meters_.end(), seconds,
			[](double s, const TimeSignature &meter) { return s < meter.seconds; });
	return after == meters_.begin() ? meters_.front() : *(after - 1);
}

} // namespace cadenza::midi
