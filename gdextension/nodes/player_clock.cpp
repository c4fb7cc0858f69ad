#include "nodes/player_clock.h"

#include "core/util/shared_registry.h"
#include "nodes/heard_clock.h"

#include <atomic>

namespace cadenza {

namespace {

std::atomic<int64_t> player_queries{0};

} // namespace

std::shared_ptr<PlayerClock> PlayerClock::shared(const gd::Node &player) {
	static util::SharedRegistry<uint64_t, PlayerClock> clocks;
	const auto id = static_cast<uint64_t>(player.get_instance_id());
	return clocks.get(id, [id] { return std::make_shared<PlayerClock>(id); });
}

int64_t PlayerClock::queries() {
	return player_queries.load(std::memory_order_relaxed);
}

gd::Node PlayerClock::player() const {
	return gd::Node(gd::api::object_get_instance_from_id(player_id_));
}

bool PlayerClock::present() {
	now();
	return present_;
}

bool PlayerClock::alive() {
	now();
	return alive_;
}

const PlayerState &PlayerClock::now() {
	const int64_t frame = gd::Engine::singleton().get_process_frames();
	if (frame != frame_) {
		frame_ = frame;
		const gd::Node node = player();
		alive_ = static_cast<bool>(node);
		present_ = alive_ && node.is_inside_tree();
		if (present_) {
			refresh(node);
		} else {
			state_ = {};
		}
	}
	return state_;
}

void PlayerClock::refresh(const gd::Node &node) {
	player_queries.fetch_add(1, std::memory_order_relaxed);
	PlayerState state;
	double position = 0.0;
	if (auto player = object_cast<gd::AudioStreamPlayer>(node)) {
		state.playing = player.is_playing();
		state.stream = player.get_stream();
		position = player.get_playback_position();
		state.bus = player.get_bus();
	} else if (auto player3d = object_cast<gd::AudioStreamPlayer3D>(node)) {
		state.playing = player3d.is_playing();
		state.stream = player3d.get_stream();
		position = player3d.get_playback_position();
		state.bus = player3d.get_bus();
	}
	if (state.playing && state.stream.is_valid()) {
		state.length_seconds = state.stream->get_length();
		state.heard_seconds = position + past_last_mix();
	}
	state_ = std::move(state);
}

} // namespace cadenza
