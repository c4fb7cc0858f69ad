// How far what the listener hears is past the audio server's last mix.
#pragma once

namespace cadenza {

// The time since the last mix, less the output latency. Under the movie writer each frame's mix is
// made in step with the frame, so the time since it is only the wall clock's noise and is left out:
// a render then gives the same frames every time.
double past_last_mix();

} // namespace cadenza
