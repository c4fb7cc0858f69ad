#include "nodes/midi_renderer.h"

#include "binding/errors.h"
#include "core/midi/midi_render.h"
#include "core/midi/smf_reader.h"

#include <bit>
#include <cstring>
#include <span>
#include <string>

namespace cadenza {

void MidiRenderer::bind_members(gd::ClassBinder<MidiRenderer> &b) {
	b.method("render_file", &MidiRenderer::render_file, {"path", "soundfont"}, {gd::Variant(gd::String())});
}

gd::Ref<gd::AudioStreamWAV> MidiRenderer::render_file(const gd::String &path, const gd::String &soundfont) {
	const std::string name = path.utf8();
	// Checked first, so a missing file gets this message rather than FileAccess's.
	if (!gd::FileAccess::file_exists(path)) {
		GD_ERROR("MidiRenderer: no file '" + name + "'");
		return {};
	}
	// Through FileAccess, so res:// and user:// paths work, in exported games too.
	const gd::PackedByteArray bytes = gd::FileAccess::get_file_as_bytes(path);
	const midi::SmfResult smf = midi::parse_smf(std::span(bytes.data(), static_cast<size_t>(bytes.size())));
	if (!smf.ok()) {
		GD_ERROR("MidiRenderer: '" + name + "' is not a readable MIDI file: " + smf.error.describe());
		return {};
	}
	midi::RenderOptions options = midi::playback_options();
	if (soundfont.length() > 0) {
		options.soundfont = soundfont.utf8();
	}
	const midi::RenderResult audio = midi::render_midi(*smf.file, options);
	if (!audio.ok()) {
		GD_ERROR("MidiRenderer: cannot render '" + name + "': " + audio.error);
		return {};
	}
	const std::vector<int16_t> pcm = midi::to_pcm16(audio.samples);
	gd::PackedByteArray data;
	data.resize(static_cast<int64_t>(pcm.size() * sizeof(int16_t)));
	if (!pcm.empty()) {
		static_assert(std::endian::native == std::endian::little, "AudioStreamWAV's data is little-endian");
		std::memcpy(data.data(), pcm.data(), pcm.size() * sizeof(int16_t));
	}
	auto stream = gd::create_ref<gd::AudioStreamWAV>(gd::AudioStreamWAV::get_class_static());
	stream->set_format(gd::AudioStreamWAV::FORMAT_16_BITS);
	stream->set_mix_rate(audio.sample_rate);
	stream->set_stereo(audio.channels == 2);
	stream->set_data(data);
	return stream;
}

} // namespace cadenza
