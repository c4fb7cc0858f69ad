#include "nodes/stream_analysis.h"

#include "core/features/audio_analyzer.h"
#include "core/features/onset_realign.h"
#include "core/util/shared_registry.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace cadenza {

StreamAnalysis::StreamAnalysis(const gd::Ref<gd::AudioStream> &stream, int64_t frame_rate, double sample_rate) :
		stream_(stream),
		frame_rate_(frame_rate),
		sample_rate_(sample_rate),
		length_seconds_(std::min(stream->get_length(), max_seconds)) {
	frames_.resize(static_cast<size_t>(std::ceil(length_seconds_ * static_cast<double>(frame_rate_))) + 1);
	worker_ = std::thread([this] { run(); });
}

std::shared_ptr<StreamAnalysis> StreamAnalysis::shared(
		const gd::Ref<gd::AudioStream> &stream, int64_t frame_rate, double sample_rate) {
	static util::SharedRegistry<std::tuple<GDExtensionObjectPtr, int64_t, double>, StreamAnalysis> analyses;
	return analyses.get({stream.ptr(), frame_rate, sample_rate},
			[&] { return std::make_shared<StreamAnalysis>(stream, frame_rate, sample_rate); });
}

StreamAnalysis::~StreamAnalysis() {
	stopping_.store(true, std::memory_order_release);
	wait();
}

void StreamAnalysis::wait() {
	if (worker_.joinable()) {
		worker_.join();
	}
}

void StreamAnalysis::run() {
	const auto finish = [&](std::string why) {
		error_ = std::move(why);
		finished_.store(true, std::memory_order_release);
	};
	if (!(length_seconds_ > 0.0)) {
		return finish("the stream has no length (a generator or microphone?): it can only be listened to live");
	}
	std::string error;
	auto analyzer = features::AudioAnalyzer::create(
			{static_cast<int64_t>(std::lround(sample_rate_)), frame_rate_, features::DeltaMode::Causal}, &error);
	if (!analyzer) {
		return finish(error);
	}
	gd::Ref<gd::AudioStreamPlayback> playback = stream_->instantiate_playback();
	if (playback.is_null()) {
		return finish("the stream gives no playback to analyse");
	}
	playback->start(0.0);
	const auto total = static_cast<int64_t>(std::ceil(length_seconds_ * sample_rate_));
	int64_t made = 0;
	auto keep = [&](const features::Frame &f) {
		if (made < static_cast<int64_t>(frames_.size())) {
			frames_[static_cast<size_t>(made)] = f;
			ready_.store(++made, std::memory_order_release);
		}
	};
	// The stream is analysed ahead of its playback: each onset is put back on the frame where it
	// was heard (a frame is ready once the frames its onsets are flagged on are made).
	auto realigner = std::make_unique<features::OnsetRealigner>(
			static_cast<int>(std::lround(analyzer->onset_delay_seconds() * static_cast<double>(frame_rate_))));
	// Offline, on two threads: this one analyses, the analyser's reading thread mixes the stream.
	int64_t mixed = 0;
	const auto mix = [&](float *interleaved, int64_t capacity) -> int64_t {
		const int64_t want = std::min(capacity, total - mixed);
		if (want <= 0 || stopping_.load(std::memory_order_acquire)) {
			return 0;
		}
		const gd::PackedVector2Array chunk = playback->mix_audio(1.0f, want);
		const int64_t got = std::max<int64_t>(0, chunk.size());
		const gd::Vector2 *samples = chunk.data();
		for (int64_t i = 0; i < got; ++i) {
			interleaved[2 * i] = samples[i].x;
			interleaved[2 * i + 1] = samples[i].y;
		}
		mixed += got;
		return got;
	};
	analyzer->analyse_offline(2, mix, [&](const features::Frame &f) { realigner->push(f, keep); });
	playback->stop();
	realigner->flush(keep);
	finish("");
}

} // namespace cadenza
