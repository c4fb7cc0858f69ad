// The features of an audio bus, made as the bus is mixed: what plays on it, a microphone, a
// generator. The analysis adds an AudioEffectCapture at the end of the bus's effects (so it hears
// what the listener hears) and removes it with its last user; the user never touches the bus.
//
// The audio thread only fills the capture's ring (Godot's own, lock-free). A worker thread of the
// analysis drains it into the feature engine, so the per-frame path reads finished frames and
// allocates nothing. Reading the ring goes through Godot's get_buffer, which allocates its packed
// array, on the worker only.
#pragma once

#include "binding/class_db.h"
#include "core/features/audio_analyzer.h"
#include "core/performance/frame_source.h"

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace cadenza {

class LiveAnalysis final : public performance::FrameSource {
public:
	// The analysis of `bus` that every modifier listening to it shares (one feature engine per bus,
	// however many characters): made on first use, freed, capture removed, with its last user.
	// Null, with a message, when there is no such bus. An analysis no longer on_its_bus() is not shared.
	static std::shared_ptr<LiveAnalysis> shared(const gd::StringName &bus, int64_t frame_rate, std::string *error);

	LiveAnalysis(std::unique_ptr<features::AudioAnalyzer> analyzer, gd::Ref<gd::AudioEffectCapture> capture,
			gd::StringName bus);
	~LiveAnalysis() override; // stops the worker, removes the capture
	LiveAnalysis(const LiveAnalysis &) = delete;
	LiveAnalysis &operator=(const LiveAnalysis &) = delete;

	const gd::StringName &bus() const { return bus_; }
	// False once the capture no longer sits on a bus of that name (the bus was renamed or removed):
	// then the analysis hears another bus, or none. Main thread; cheap enough for every frame.
	bool on_its_bus() const;
	// Where on the frames' clock the listener is now: the audio mixed into the bus so far, plus the
	// time since the last mix, minus the output latency. Main thread.
	double heard_seconds() const;

	int64_t ready() const override { return ready_.load(std::memory_order_acquire); }
	// Half the ring back: the worker writes the other half, so a frame being read is never rewritten.
	int64_t oldest() const override;
	const features::Frame &frame(int64_t i) const override;
	bool finished() const override { return false; }

	static constexpr double ring_seconds = 8.0;	   // frames kept (the modifier warms up over 2 s)
	static constexpr double capture_seconds = 0.5; // what the capture buffers for the worker

private:
	void run();

	std::unique_ptr<features::AudioAnalyzer> analyzer_;
	gd::Ref<gd::AudioEffectCapture> capture_;
	gd::StringName bus_;
	double sample_rate_;
	std::vector<features::Frame> ring_; // sized once
	std::atomic<int64_t> ready_{0};
	std::atomic<bool> stopping_{false};
	std::thread worker_;
};

} // namespace cadenza
