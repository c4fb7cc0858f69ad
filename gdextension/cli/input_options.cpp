#include "cli/input_options.h"

#include "cli/input_analysis.h"
#include "cli/report.h"

namespace cadenza::cli {

std::vector<OptionSpec> with_input_options(std::initializer_list<OptionSpec> own) {
	std::vector<OptionSpec> all(own);
	all.insert(all.end(), {{"--fps", "a whole number from 1 to 1000"}, {"--delta", "causal or centred"},
								  {"--beats-from-onsets", nullptr}, {"--quiet", nullptr}});
	return all;
}

bool input_options(const Arguments &a, InputOptions *o) {
	o->in = a.positional[0];
	if (!whole_number(a, "--fps", 1, InputOptions::max_frame_rate, InputOptions::default_frame_rate, &o->fps)) {
		return false;
	}
	const std::string delta = a.get("--delta", "causal");
	if (delta != "causal" && delta != "centred") {
		usage("--delta is causal or centred");
		return false;
	}
	o->delta = delta == "centred" ? features::DeltaMode::Centred : features::DeltaMode::Causal;
	o->quiet = a.has("--quiet");
	o->beats_from_onsets = a.has("--beats-from-onsets");
	if (o->beats_from_onsets && !is_midi_file(o->in)) {
		usage("--beats-from-onsets is for MIDI input");
		return false;
	}
	return true;
}

} // namespace cadenza::cli
