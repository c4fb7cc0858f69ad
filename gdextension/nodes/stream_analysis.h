// The features of an AudioStream, computed ahead of its playback on a thread of its own.
//
// A private playback of the stream is mixed in chunks (what the audio server does for players)
// and fed to the one feature engine; frames become readable as they are made, so a modifier reads
// the frame for whatever position the listener hears, seeks included, with nothing computed on
// the per-frame path. Being ahead, it puts each onset back on the frame where it was heard
// (OnsetRealigner: the onset detector flags it about 50 ms late), so the gestures that turn on a
// note turn as it sounds. Streams without a length (generators, microphones) are captured live
// instead (LiveAnalysis), and their onsets keep the detector's delay.
#pragma once

#include "binding/class_db.h"
#include "core/features/feature_schema.h"
#include "core/performance/frame_source.h"

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace cadenza {

class StreamAnalysis final : public performance::FrameSource {
public:
	// `sample_rate`: the rate the stream's playback mixes at (the audio server's mix rate).
	StreamAnalysis(const gd::Ref<gd::AudioStream> &stream, int64_t frame_rate, double sample_rate);
	~StreamAnalysis() override; // stops the worker
	StreamAnalysis(const StreamAnalysis &) = delete;
	StreamAnalysis &operator=(const StreamAnalysis &) = delete;

	// The analysis of `stream` that every modifier listening to it shares (one feature engine per
	// music source, however many characters): made on first use, freed with its last user.
	static std::shared_ptr<StreamAnalysis> shared(
			const gd::Ref<gd::AudioStream> &stream, int64_t frame_rate, double sample_rate);

	// Blocks until every frame is made (for baking, and for a movie's frames).
	void wait();

	GDExtensionObjectPtr stream() const { return stream_.ptr(); }
	double length_seconds() const { return length_seconds_; }
	int64_t ready() const override { return ready_.load(std::memory_order_acquire); }
	int64_t oldest() const override { return 0; }
	const features::Frame &frame(int64_t i) const override { return frames_[static_cast<size_t>(i)]; }
	bool finished() const override { return finished_.load(std::memory_order_acquire); }
	// Why the analysis stopped early; read once finished() is true. Empty when all went well.
	const std::string &error() const { return error_; }

	// The longest stream analysed; 30 min of frames is about 40 MB.
	static constexpr double max_seconds = 30.0 * 60.0;

private:
	void run();

	gd::Ref<gd::AudioStream> stream_;
	int64_t frame_rate_;
	double sample_rate_;
	double length_seconds_;
	std::vector<features::Frame> frames_; // reserved once: readers never see it move
	std::atomic<int64_t> ready_{0};
	std::atomic<bool> finished_{false}, stopping_{false};
	std::string error_;
	std::thread worker_;
};

} // namespace cadenza
