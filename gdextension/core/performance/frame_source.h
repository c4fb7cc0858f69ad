// What a performance steps its gestures on: feature frames that another thread may be making, read
// by index. In the node, StreamAnalysis makes a stream's frames ahead of its playback and
// LiveAnalysis a bus's frames as its audio is mixed; a FrameList holds frames made beforehand (a
// MIDI file's analysis, a file the command line analysed).
#pragma once

#include "core/features/feature_schema.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace cadenza::performance {

class FrameSource {
public:
	FrameSource();
	virtual ~FrameSource() = default;
	FrameSource(const FrameSource &) = delete;
	FrameSource &operator=(const FrameSource &) = delete;
	// Names these frames and no others, ever (never 0): for what is shared between the performances
	// that step on the same frames (model::StreamKey).
	uint64_t serial() const { return serial_; }
	// Frames made so far; frame(i) may be read for oldest() <= i < ready(), from any thread.
	virtual int64_t ready() const = 0;
	virtual int64_t oldest() const = 0;
	virtual const features::Frame &frame(int64_t i) const = 0;
	// No frame will follow the ready ones (a stream analysed to its end).
	virtual bool finished() const = 0;

private:
	uint64_t serial_;
};

// Frames made beforehand, all ready.
class FrameList final : public FrameSource {
public:
	explicit FrameList(std::vector<features::Frame> frames) : frames_(std::move(frames)) {}
	int64_t ready() const override { return static_cast<int64_t>(frames_.size()); }
	int64_t oldest() const override { return 0; }
	const features::Frame &frame(int64_t i) const override { return frames_[static_cast<size_t>(i)]; }
	bool finished() const override { return true; }

private:
	std::vector<features::Frame> frames_;
};

} // namespace cadenza::performance
