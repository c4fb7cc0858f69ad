#include "nodes/gesture_model_resource.h"

#include "binding/errors.h"
#include "core/model/onnxruntime_library.h"

#include <utility>

namespace cadenza {

namespace {

constexpr const char *model_extension = "onnx";

gd::Ref<GestureModelLoader> &registered_loader() {
	static gd::Ref<GestureModelLoader> loader; // main thread only: set at load, cleared at unload
	return loader;
}

} // namespace

void GestureModelResource::bind_members(gd::ClassBinder<GestureModelResource> &b) {
	using Self = GestureModelResource;
	b.method("get_model_name", &Self::get_model_name);
	b.method("get_description", &Self::get_description);
	b.method("get_licence", &Self::get_licence);
	b.method("get_channels", &Self::get_channels);
	b.method("get_frame_rate", &Self::get_frame_rate);
	// What the file says of itself, shown in the inspector; the file is the resource, so nothing is stored.
	constexpr uint32_t shown = gd::PROPERTY_USAGE_EDITOR | gd::PROPERTY_USAGE_READ_ONLY;
	b.property({"model_name", gd::PROPERTY_HINT_NONE, "", shown}, "", "get_model_name");
	b.property({"description", gd::PROPERTY_HINT_MULTILINE_TEXT, "", shown}, "", "get_description");
	b.property({"licence", gd::PROPERTY_HINT_NONE, "", shown}, "", "get_licence");
	b.property({"channels", gd::PROPERTY_HINT_NONE, "", shown}, "", "get_channels");
	b.property({"frame_rate", gd::PROPERTY_HINT_NONE, "", shown}, "", "get_frame_rate");
}

gd::Ref<GestureModelResource> GestureModelResource::read(const gd::String &path, std::string *error) {
	const std::string name = path.utf8();
	// Through FileAccess, so res:// paths inside an exported game's .pck work too.
	const gd::PackedByteArray bytes = gd::FileAccess::get_file_as_bytes(path);
	if (bytes.is_empty()) {
		*error = "cannot read '" + name + "'";
		return {};
	}
	auto content = std::make_shared<const std::string>(
			reinterpret_cast<const char *>(bytes.data()), static_cast<size_t>(bytes.size()));
	model::ModelInfo info;
	if (model::onnxruntime(nullptr)) {
		const auto checked = model::GestureModel::load_memory(content->data(), content->size(), error);
		if (!checked) {
			*error = "'" + name + "' " + *error;
			return {};
		}
		info = checked->info();
	}
	auto resource = gd::create_ref<GestureModelResource>();
	resource->bytes_ = std::move(content);
	resource->info_ = std::move(info);
	return resource;
}

gd::String GestureModelResource::get_model_name() const {
	return gd::String(info_.name);
}

gd::String GestureModelResource::get_description() const {
	return gd::String(info_.description);
}

gd::String GestureModelResource::get_licence() const {
	return gd::String(info_.licence);
}

gd::PackedStringArray GestureModelResource::get_channels() const {
	gd::PackedStringArray names;
	for (const features::Channel channel : info_.channels) {
		names.push_back(gd::String(features::info(channel).name));
	}
	return names;
}

int64_t GestureModelResource::get_frame_rate() const {
	return info_.frame_rate;
}

void GestureModelLoader::bind_members(gd::ClassBinder<GestureModelLoader> &b) {
	using Self = GestureModelLoader;
	using Virtuals = gd::ResourceFormatLoader::Virtuals;
	b.override_virtual<&Self::_get_recognized_extensions>(Virtuals::_get_recognized_extensions);
	b.override_virtual<&Self::_handles_type>(Virtuals::_handles_type);
	b.override_virtual<&Self::_get_resource_type>(Virtuals::_get_resource_type);
	b.override_virtual<&Self::_load>(Virtuals::_load);
}

void GestureModelLoader::add() {
	// Only a host that is not Godot (tools/extension_host, listing what the library registers) has
	// no ResourceLoader; there is nothing to load models for then.
	if (!gd::ResourceLoader::singleton()) {
		return;
	}
	registered_loader() = gd::create_ref<GestureModelLoader>();
	gd::ResourceLoader::singleton().add_resource_format_loader(
			gd::Ref<gd::ResourceFormatLoader>::share(registered_loader().ptr()), false);
}

void GestureModelLoader::remove() {
	if (registered_loader().is_valid()) {
		gd::ResourceLoader::singleton().remove_resource_format_loader(
				gd::Ref<gd::ResourceFormatLoader>::share(registered_loader().ptr()));
		registered_loader() = {};
	}
}

gd::PackedStringArray GestureModelLoader::_get_recognized_extensions() const {
	gd::PackedStringArray extensions;
	extensions.push_back(model_extension);
	return extensions;
}

bool GestureModelLoader::_handles_type(const gd::StringName &type) const {
	return type == GestureModelResource::get_class_static() || type == gd::Resource::get_class_static();
}

gd::String GestureModelLoader::_get_resource_type(const gd::String &path) const {
	return path.utf8().ends_with(std::string(".") + model_extension) ? gd::String(GestureModelResource::class_name)
																	 : gd::String();
}

gd::Variant GestureModelLoader::_load(const gd::String &path, const gd::String &, bool, int64_t) const {
	std::string error;
	gd::Ref<GestureModelResource> resource = GestureModelResource::read(path, &error);
	if (resource.is_null()) {
		const bool missing = !gd::FileAccess::file_exists(path);
		GD_ERROR("GestureModel: " + error);
		return gd::Variant(static_cast<int64_t>(missing ? gd::ERR_FILE_NOT_FOUND : gd::ERR_FILE_CORRUPT));
	}
	return gd::Variant(resource);
}

} // namespace cadenza
