#include "nodes/live_analysis.h"

#include "core/features/capture_drain.h"
#include "core/util/shared_registry.h"
#include "nodes/heard_clock.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace cadenza {

namespace {
constexpr std::chrono::milliseconds poll_interval{4}; // well inside a mix (10-93 ms)

// Where `capture` sits among the buses' effects, or {-1, -1}: buses can be renamed and reordered
// after it was added, so it is looked up rather than remembered.
std::pair<int64_t, int64_t> find_effect(gd::AudioServer audio, GDExtensionObjectPtr capture) {
	for (int64_t bus = 0; bus < audio.get_bus_count(); ++bus) {
		for (int64_t effect = 0; effect < audio.get_bus_effect_count(bus); ++effect) {
			if (audio.get_bus_effect(bus, effect).ptr() == capture) {
				return {bus, effect};
			}
		}
	}
	return {-1, -1};
}
} // namespace

std::shared_ptr<LiveAnalysis> LiveAnalysis::shared(const gd::StringName &bus, int64_t frame_rate, std::string *error) {
	static util::SharedRegistry<std::pair<std::string, int64_t>, LiveAnalysis> analyses;
	const std::string name = bus.utf8();
	const auto on_its_bus = [](const LiveAnalysis &analysis) { return analysis.on_its_bus(); };
	return analyses.get({name, frame_rate}, on_its_bus, [&]() -> std::shared_ptr<LiveAnalysis> {
		gd::AudioServer audio = gd::AudioServer::singleton();
		const int64_t index = audio.get_bus_index(bus);
		if (index < 0) {
			*error = "there is no audio bus '" + name + "'";
			return nullptr;
		}
		auto analyzer = features::AudioAnalyzer::create(
				{static_cast<int64_t>(std::lround(audio.get_mix_rate())), frame_rate, features::DeltaMode::Causal},
				error);
		if (!analyzer) {
			return nullptr;
		}
		auto capture = gd::create_ref<gd::AudioEffectCapture>();
		capture->set_buffer_length(static_cast<float>(capture_seconds));
		audio.add_bus_effect(index, gd::Ref<gd::AudioEffect>(*capture));
		return std::make_shared<LiveAnalysis>(std::move(analyzer), std::move(capture), bus);
	});
}

bool LiveAnalysis::on_its_bus() const {
	gd::AudioServer audio = gd::AudioServer::singleton();
	const int64_t bus = audio.get_bus_index(bus_);
	for (int64_t effect = 0; bus >= 0 && effect < audio.get_bus_effect_count(bus); ++effect) {
		if (audio.get_bus_effect(bus, effect).ptr() == capture_.ptr()) {
			return true;
		}
	}
	return false;
}

LiveAnalysis::LiveAnalysis(std::unique_ptr<features::AudioAnalyzer> analyzer, gd::Ref<gd::AudioEffectCapture> capture,
		gd::StringName bus) :
		analyzer_(std::move(analyzer)),
		capture_(std::move(capture)),
		bus_(std::move(bus)),
		sample_rate_(static_cast<double>(analyzer_->settings().sample_rate)) {
	ring_.resize(static_cast<size_t>(std::ceil(ring_seconds * static_cast<double>(analyzer_->settings().frame_rate))));
	worker_ = std::thread([this] { run(); });
}

LiveAnalysis::~LiveAnalysis() {
	stopping_.store(true, std::memory_order_release);
	worker_.join();
	gd::AudioServer audio = gd::AudioServer::singleton();
	if (const auto [bus, effect] = find_effect(audio, capture_.ptr()); bus >= 0) {
		audio.remove_bus_effect(bus, effect);
	}
}

double LiveAnalysis::heard_seconds() const {
	const double mixed = static_cast<double>(capture_->get_pushed_frames()) / sample_rate_;
	return std::max(0.0, mixed + past_last_mix());
}

int64_t LiveAnalysis::oldest() const {
	return std::max<int64_t>(0, ready() - static_cast<int64_t>(ring_.size() / 2));
}

const features::Frame &LiveAnalysis::frame(int64_t i) const {
	return ring_[static_cast<size_t>(i) % ring_.size()];
}

void LiveAnalysis::run() {
	// The capture as CaptureDrain reads it. get_buffer allocates its packed array: on this worker only.
	struct Capture {
		gd::Ref<gd::AudioEffectCapture> &capture;
		int64_t available() { return capture->get_frames_available(); }
		int64_t read(float *interleaved, int64_t count) {
			const gd::PackedVector2Array chunk = capture->get_buffer(count);
			const gd::Vector2 *samples = chunk.data();
			for (int64_t i = 0; i < chunk.size(); ++i) {
				interleaved[2 * i] = samples[i].x;
				interleaved[2 * i + 1] = samples[i].y;
			}
			return chunk.size();
		}
		int64_t discarded() { return capture->get_discarded_frames(); }
	} capture{capture_};
	features::CaptureDrain drain;
	int64_t made = 0;
	auto keep = [&](const features::Frame &f) {
		ring_[static_cast<size_t>(made) % ring_.size()] = f;
		ready_.store(++made, std::memory_order_release);
	};
	// Bounded work between the checks: the destructor's join waits one pass at most.
	while (!stopping_.load(std::memory_order_acquire)) {
		if (!drain.pass(capture, *analyzer_, keep)) {
			std::this_thread::sleep_for(poll_interval);
		}
	}
}

} // namespace cadenza
