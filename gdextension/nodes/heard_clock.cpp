#include "nodes/heard_clock.h"

#include "binding/class_db.h"

namespace cadenza {

bool writing_movie() {
	// The movie path is set on the command line before any scene runs: read once, not per frame.
	static const bool writing = gd::Engine::singleton().get_write_movie_path().length() > 0;
	return writing;
}

double past_last_mix() {
	const gd::AudioServer audio = gd::AudioServer::singleton();
	return (writing_movie() ? 0.0 : audio.get_time_since_last_mix()) - audio.get_output_latency();
}

} // namespace cadenza
