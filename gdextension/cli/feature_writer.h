// Writes what the command line computes: feature frames for the training pipeline (a float32 .npy
// matrix, frames x channels, with the schema as JSON beside it, or CSV) and gesture offsets (CSV).
// Files appear whole or not at all (written aside, renamed).
#pragma once

#include "core/features/feature_schema.h"
#include "core/gestures/body_offsets.h"

#include <string>
#include <vector>

namespace cadenza::cli {

struct FeatureMetadata {
	std::string source;
	std::string source_kind; // "audio" or "midi"
	int64_t sample_rate = 0; // of the analysed audio; 0 for MIDI
	int64_t frame_rate = 0;
	std::string delta; // "causal" or "centred"
	int lookahead_frames = 0;
	double window_seconds = 0.0;
	double analysis_rate = 0.0;		   // Hz; 0 for MIDI
	int hop_samples = 0;			   // the analysis hop, at analysis_rate; 0 for MIDI
	int halvings = 0;				   // of the audio's rate, to analysis_rate
	double filter_delay_seconds = 0.0; // of the audio's rate halving
	features::ChannelSet provided;
};

// The schema file's path for a features file: OUT.npy -> OUT.schema.json.
std::string schema_path_for(const std::string &features_path);
bool write_npy(const std::string &path, const std::vector<features::Frame> &frames, std::string *error);
// A float32 matrix, rows x columns, row-major.
bool write_npy_matrix(
		const std::string &path, int64_t rows, int64_t columns, const std::vector<float> &values, std::string *error);
// Frames from a features .npy as write_npy writes them (float32, frames x channel_count). Frame k
// gets index k and time k / frame_rate.
bool read_npy(const std::string &path, int64_t frame_rate, std::vector<features::Frame> *frames, std::string *error);
bool write_csv(const std::string &path, const std::vector<features::Frame> &frames, std::string *error);
// A pose of the gestures: its time, the latest feature frame stepped on for it, and the offsets.
struct GesturePose {
	double time = 0.0;
	features::Frame frame;
	gestures::BodyOffsets offsets;
};
// time, beat, rms, loudness_db (of the pose's frame), then per joint <Joint>_x/_y/_z (rotation
// vector, degrees) and root_x/_y/_z (cm).
bool write_gesture_csv(const std::string &path, const std::vector<GesturePose> &poses, std::string *error);
// The schema of a features file, JSON: the metadata, the engine's framing of audio (its hop at the
// analysis rate, the halvings of the input's rate to it, and halfband_taps, the whole filter every
// halving applies: HalfbandDecimator::impulse_response()) and every channel.
bool write_schema(const std::string &path, const FeatureMetadata &metadata, int64_t frames, std::string *error);

} // namespace cadenza::cli
