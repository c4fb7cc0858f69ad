// A feature frame as scripts see it: a Dictionary from channel name ("tempo", "beat", ...) to value.
#pragma once

#include "binding/builtins.h"
#include "core/features/feature_schema.h"

namespace cadenza {

inline gd::Dictionary feature_dictionary(const features::Frame &frame) {
	gd::Dictionary features;
	for (int c = 0; c < features::channel_count; ++c) {
		const auto channel = static_cast<features::Channel>(c);
		features.set(gd::Variant(gd::String(features::info(channel).name)), gd::Variant(double{frame[channel]}));
	}
	return features;
}

} // namespace cadenza
