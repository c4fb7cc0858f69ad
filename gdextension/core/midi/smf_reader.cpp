#include "core/midi/smf_reader.h"

#include <algorithm>
#include <cstdio>
#include <fstream>

namespace cadenza::midi {

namespace {

// Thrown inside the reader only; parse_smf turns it into an SmfError.
struct Failure {
	size_t offset;
	std::string message;
};

std::string hex(unsigned value) {
	char text[16];
	std::snprintf(text, sizeof text, "0x%02X", value);
	return text;
}

struct TimedEvent {
	int64_t tick;
	size_t offset;
	Event event;
};

class Reader {
public:
	explicit Reader(std::span<const uint8_t> bytes) : bytes_(bytes) {}

	MidiFile read() {
		read_header();
		size_t position = first_chunk_;
		int tracks_read = 0;
		while (tracks_read < file_.track_count) {
			if (position == bytes_.size()) {
				fail(position, "the file ends after " + std::to_string(tracks_read) + " of " +
									   std::to_string(file_.track_count) + " tracks");
			}
			if (bytes_.size() - position < 8) {
				fail(position, "the file ends inside a chunk header");
			}
			const uint32_t length = u32(position + 4);
			const size_t data = position + 8;
			if (length > bytes_.size() - data) {
				fail(position + 4, "chunk length " + std::to_string(length) + " runs past the end of the file (" +
										   std::to_string(bytes_.size() - data) + " bytes left)");
			}
			if (tag(position, "MTrk")) {
				read_track(data, data + length);
				++tracks_read;
			} // other chunks are skipped, as the standard asks
			position = data + length;
		}
		return finish();
	}

private:
	[[noreturn]] static void fail(size_t offset, std::string message) { throw Failure{offset, std::move(message)}; }

	bool tag(size_t at, const char *name) const {
		return bytes_.size() - at >= 4 && std::equal(name, name + 4, bytes_.begin() + static_cast<ptrdiff_t>(at));
	}
	// Callers have checked the bytes are there.
	uint32_t u32(size_t at) const {
		return uint32_t(bytes_[at]) << 24 | uint32_t(bytes_[at + 1]) << 16 | uint32_t(bytes_[at + 2]) << 8 |
			   bytes_[at + 3];
	}
	uint16_t u16(size_t at) const { return static_cast<uint16_t>(bytes_[at] << 8 | bytes_[at + 1]); }

	void read_header() {
		if (bytes_.empty()) {
			fail(0, "the file is empty");
		}
		if (!tag(0, "MThd")) {
			const size_t have = std::min<size_t>(bytes_.size(), 4);
			if (std::equal(bytes_.begin(), bytes_.begin() + static_cast<ptrdiff_t>(have), "MThd")) {
				fail(have, "the file ends inside the MThd header");
			}
			fail(0, "not a Standard MIDI File (no MThd header)");
		}
		if (bytes_.size() < 8) {
			fail(bytes_.size(), "the file ends inside the MThd header");
		}
		const uint32_t length = u32(4);
		if (length < 6) {
			fail(4, "header length " + std::to_string(length) + " is shorter than 6");
		}
		if (length > bytes_.size() - 8) {
			fail(bytes_.size(), "the file ends inside the MThd header (length " + std::to_string(length) + ", " +
										std::to_string(bytes_.size() - 8) + " bytes left)");
		}
		first_chunk_ = 8 + size_t(length); // a longer header's extra bytes are skipped

		file_.format = u16(8);
		if (file_.format == 2) {
			fail(8, "format 2 (independent sequences) is not supported");
		}
		if (file_.format > 2) {
			fail(8, "unknown format " + std::to_string(file_.format));
		}
		file_.track_count = u16(10);
		if (file_.track_count == 0) {
			fail(10, "the file declares no tracks");
		}
		if (file_.format == 0 && file_.track_count != 1) {
			fail(10, "a format 0 file must have one track, this one declares " + std::to_string(file_.track_count));
		}
		const uint16_t division = u16(12);
		if (division & 0x8000) {
			const int frames = -static_cast<int8_t>(division >> 8);
			if (frames != 24 && frames != 25 && frames != 29 && frames != 30) {
				fail(12, "SMPTE division with " + std::to_string(frames) + " frames a second (24, 25, 29 or 30)");
			}
			if ((division & 0xFF) == 0) {
				fail(13, "SMPTE division with 0 ticks a frame");
			}
			file_.smpte_frames_per_second = frames;
			file_.smpte_ticks_per_frame = division & 0xFF;
		} else {
			if (division == 0) {
				fail(12, "division of 0 ticks per quarter note");
			}
			file_.ticks_per_quarter = division;
		}
	}

	// A variable-length quantity: at most 4 bytes (values up to 0x0FFFFFFF), all before `end`.
	uint32_t varlen(size_t &position, size_t end, const char *what) const {
		const size_t start = position;
		uint32_t value = 0;
		for (int i = 0; i < 4; ++i) {
			if (position >= end) {
				fail(position, std::string("the track ends inside ") + what);
			}
			const uint8_t byte = bytes_[position++];
			value = value << 7 | (byte & 0x7F);
			if (!(byte & 0x80)) {
				return value;
			}
		}
		fail(start, std::string(what) + " is longer than 4 bytes");
	}

	void read_track(size_t position, size_t end) {
		const int track = static_cast<int>(track_ends_.size());
		int64_t tick = 0;
		uint8_t running_status = 0;
		while (true) {
			if (position >= end) {
				fail(end, "track " + std::to_string(track) + " ends without an end-of-track event");
			}
			tick += varlen(position, end, "a delta time");
			if (position >= end) {
				fail(position, "the track ends after a delta time, before its event");
			}
			const size_t event_start = position;
			uint8_t status = bytes_[position];
			if (status & 0x80) {
				++position;
				if (status < 0xF0) {
					running_status = status;
				}
			} else if (running_status == 0) {
				fail(position, "data byte " + hex(status) + " with no running status");
			} else {
				status = running_status;
			}

			if (status == 0xFF) {
				if (position >= end) {
					fail(position, "the track ends inside a meta event");
				}
				const uint8_t type = bytes_[position++];
				const size_t length_offset = position;
				const uint32_t length = varlen(position, end, "a meta event length");
				if (length > end - position) {
					fail(length_offset, "meta event length " + std::to_string(length) +
												" runs past the end of the track (" + std::to_string(end - position) +
												" bytes left)");
				}
				if (type == 0x2F) {
					track_ends_.push_back({tick, event_start});
					return; // bytes after the end of track are ignored
				}
				read_meta(type, position, length, tick);
				position += length;
			} else if (status == 0xF0 || status == 0xF7) {
				const size_t length_offset = position;
				const uint32_t length = varlen(position, end, "a sysex length");
				if (length > end - position) {
					fail(length_offset, "sysex length " + std::to_string(length) + " runs past the end of the track (" +
												std::to_string(end - position) + " bytes left)");
				}
				position += length;
			} else if (status >= 0xF0) {
				fail(event_start, "status " + hex(status) + " cannot appear in a MIDI file");
			} else {
				uint8_t data[2] = {0, 0};
				for (int i = 0; i < data_bytes(status); ++i) {
					if (position >= end) {
						fail(position, "the track ends inside a channel message");
					}
					if (bytes_[position] & 0x80) {
						fail(position, "status byte " + hex(bytes_[position]) + " where a data byte was expected");
					}
					data[i] = bytes_[position++];
				}
				if (events_.size() >= max_smf_events) {
					fail(event_start, "more than " + std::to_string(max_smf_events) + " events");
				}
				events_.push_back({tick, event_start, *Event::channel_message(0.0, status, data[0], data[1])});
			}
		}
	}

	void read_meta(uint8_t type, size_t data, uint32_t length, int64_t tick) {
		if (type == 0x51) { // set tempo: 24-bit microseconds per quarter note
			const uint32_t tempo =
					length == 3 ? uint32_t(bytes_[data]) << 16 | bytes_[data + 1] << 8 | bytes_[data + 2] : 0;
			if (tempo == 0) {
				++file_.ignored_meta_events;
			} else {
				push_capped(tempos_, TempoChange{tick, tempo}, data);
			}
		} else if (type == 0x58) { // time signature: numerator, log2(denominator), clocks, 32nds
			if (length < 2 || bytes_[data] == 0 || bytes_[data + 1] > 6) {
				++file_.ignored_meta_events;
			} else {
				const auto denominator = static_cast<uint8_t>(1 << bytes_[data + 1]);
				push_capped(meters_, TimeSignature{tick, bytes_[data], denominator}, data);
			}
		}
	}

	template <typename T> void push_capped(std::vector<T> &entries, const T &entry, size_t offset) {
		if (entries.size() >= max_smf_events) {
			fail(offset, "more than " + std::to_string(max_smf_events) + " tempo or time signature events");
		}
		entries.push_back(entry);
	}

	MidiFile finish() {
		if (file_.ticks_per_quarter > 0) {
			file_.tempo_map = TempoMap(file_.ticks_per_quarter, std::move(tempos_), std::move(meters_));
		} else {
			file_.tempo_map = TempoMap::timecode(
					file_.smpte_frames_per_second, file_.smpte_ticks_per_frame, std::move(tempos_), std::move(meters_));
		}
		for (const auto &[tick, offset] : track_ends_) {
			const double seconds = file_.tempo_map.seconds_at_tick(tick);
			if (!(seconds <= max_smf_seconds)) {
				fail(offset, "the track lasts " + std::to_string(seconds) + " s, more than the " +
									 std::to_string(static_cast<int>(max_smf_seconds / 3600)) +
									 " hours a MIDI file may last");
			}
			file_.duration = std::max(file_.duration, seconds);
		}
		// Tracks were appended in order, so a stable sort by tick merges them as the file orders them.
		std::stable_sort(events_.begin(), events_.end(),
				[](const TimedEvent &a, const TimedEvent &b) { return a.tick < b.tick; });
		file_.events.reserve(events_.size());
		for (TimedEvent &timed : events_) {
			timed.event.time = file_.tempo_map.seconds_at_tick(timed.tick);
			file_.events.push_back(timed.event);
		}
		return std::move(file_);
	}

	std::span<const uint8_t> bytes_;
	size_t first_chunk_ = 0;
	MidiFile file_;
	std::vector<TimedEvent> events_;
	std::vector<TempoChange> tempos_;
	std::vector<TimeSignature> meters_;
	struct TrackEnd {
		int64_t tick;
		size_t offset;
	};
	std::vector<TrackEnd> track_ends_;
};

} // namespace

std::string SmfError::describe() const {
	return "byte " + std::to_string(offset) + " (" + hex(static_cast<unsigned>(offset)) + "): " + message;
}

SmfResult parse_smf(std::span<const uint8_t> bytes) {
	if (bytes.size() > max_smf_bytes) {
		return {std::nullopt, {0, "the file is " + std::to_string(bytes.size()) + " bytes, more than the " +
											  std::to_string(max_smf_bytes) + " a MIDI file may have"}};
	}
	try {
		return {Reader(bytes).read(), {}};
	} catch (const Failure &failure) {
		return {std::nullopt, {failure.offset, failure.message}};
	}
}

SmfResult read_smf_file(const std::string &path) {
	std::ifstream in(path, std::ios::binary);
	if (!in) {
		return {std::nullopt, {0, "cannot open " + path}};
	}
	std::vector<uint8_t> bytes;
	char buffer[65536];
	while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
		if (bytes.size() + static_cast<size_t>(in.gcount()) > max_smf_bytes) {
			return {std::nullopt,
					{0, path + " is larger than the " + std::to_string(max_smf_bytes) + " bytes a MIDI file may have"}};
		}
		bytes.insert(bytes.end(), buffer, buffer + in.gcount());
	}
	if (in.bad()) {
		return {std::nullopt, {0, "cannot read " + path}};
	}
	return parse_smf(bytes);
}

} // namespace cadenza::midi
