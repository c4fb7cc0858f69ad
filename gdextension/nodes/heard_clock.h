// How far what the listener hears is past the audio server's last mix, and whether the frames
// keep to the wall clock at all.
#pragma once

namespace cadenza {

// Whether Godot is writing a movie (--write-movie): each frame then takes as long as it needs, its
// mix made in step with it, so nothing has to keep up with the wall clock and whatever a frame
// waits for is worth waiting for: a render is then the same every time.
bool writing_movie();

// The time since the last mix, less the output latency. Under the movie writer each frame's mix is
// made in step with the frame, so the time since it is only the wall clock's noise and is left out:
// a render then gives the same frames every time.
double past_last_mix();

} // namespace cadenza
