// What the listeners of one AudioStreamPlayer (or AudioStreamPlayer3D) hear this frame: the
// player's state and the position heard, asked of the engine once a process frame however many
// characters listen, so a crowd of a thousand costs the engine one query, not a thousand, and every
// character of a crowd hears the same moment (a seek made between two of them in one frame is heard
// by all from the next). Shared by every modifier whose source is that player (taken when the source
// is looked up, never per frame).
#pragma once

#include "binding/class_db.h"

#include <cstdint>
#include <memory>

namespace cadenza {

// What the modifier needs of a player.
struct PlayerState {
	bool playing = false;
	gd::Ref<gd::AudioStream> stream;
	double length_seconds = 0.0; // the stream's; 0: none, or no length (a microphone, a generator)
	double heard_seconds = 0.0;	 // the playback position, plus the time since the last mix, less the latency
	gd::StringName bus;

	// A stream with a length is analysed ahead; anything else (a microphone, a generator) is
	// captured from the player's bus as it plays.
	bool plays_stream() const { return playing && stream.is_valid() && length_seconds > 0.0; }
	bool plays_live() const { return playing && stream.is_valid() && !plays_stream(); }

	// No player: nothing plays. Never destroyed: its engine types must not outlive the engine.
	static const PlayerState &none() {
		static const PlayerState *nothing = new PlayerState;
		return *nothing;
	}
};

class PlayerClock {
public:
	explicit PlayerClock(uint64_t player_id) : player_id_(player_id) {}

	// The clock of `player` (an AudioStreamPlayer or AudioStreamPlayer3D), one per player.
	static std::shared_ptr<PlayerClock> shared(const gd::Node &player);

	// The player's state this process frame; asked of the engine on the frame's first call.
	const PlayerState &now();
	// False while the player is out of the tree, and once it is freed.
	bool present();
	// False once the player is freed.
	bool alive();
	uint64_t player_id() const { return player_id_; }

	// How many times players were asked for their state, by every clock: for the tests that a
	// frame's cost does not grow with its listeners.
	static int64_t queries();

private:
	gd::Node player() const; // null once freed
	void refresh(const gd::Node &player);

	uint64_t player_id_;
	int64_t frame_ = -1; // the process frame state_ was read in
	bool present_ = true, alive_ = true;
	PlayerState state_;
};

} // namespace cadenza
