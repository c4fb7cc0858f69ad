// Offline analysis of an audio file at its own sample rate, through the same AudioAnalyzer the live
// path uses, on two threads (AudioAnalyzer::analyse_offline()). Plain PCM WAV is read directly
// (core/features/wav_source.h); any other format (FLAC, OGG, MP3, ...) is decoded by running ffmpeg, when it is
// on the PATH, into a temporary float WAV, so the shipped binaries link no decoder. Spawning a
// program and writing temporary files is the command line's business, not the core's.
#pragma once

#include "core/features/audio_analyzer.h"

#include <functional>
#include <string>

namespace cadenza::cli {

struct AudioFileSummary {
	int64_t sample_rate = 0;
	int64_t samples = 0; // per channel, as read
	int64_t frames = 0;	 // feature frames produced
	int64_t sanitized_samples = 0;
	int lookahead_frames = 0;		   // how many frames ahead its MFCC deltas look
	double window_seconds = 0.0;	   // the analyser's short-time window
	double analysis_rate = 0.0;		   // the rate it analysed at (AudioAnalyzer::analysis_rate())
	int hop_samples = 0;			   // its hop at the analysis rate
	int halvings = 0;				   // of the input's rate, to the analysis rate
	double filter_delay_seconds = 0.0; // its rate-halving filters' delay
	double onset_delay_seconds = 0.0;  // how late its onset flags come (AudioAnalyzer::onset_delay_seconds())
};

// Calls on_frame for every frame of `path`, and progress(fraction) now and then. Returns false with
// a message in `error` when the file cannot be read or holds no audio.
bool analyse_audio_file(const std::string &path, int64_t frame_rate, features::DeltaMode delta,
		const std::function<void(const features::Frame &)> &on_frame, const std::function<void(double)> &progress,
		AudioFileSummary *summary, std::string *error);

} // namespace cadenza::cli
