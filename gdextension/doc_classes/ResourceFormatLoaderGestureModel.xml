<?xml version="1.0" encoding="UTF-8" ?>
<class name="ResourceFormatLoaderGestureModel" inherits="ResourceFormatLoader" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="https://raw.githubusercontent.com/godotengine/godot/master/doc/class.xsd">
	<brief_description>
		Loads [code].onnx[/code] files as [GestureModel] resources.
	</brief_description>
	<description>
		Cadenza adds one of these to [ResourceLoader] when the extension loads and removes it when it unloads; there is no need to make another. It recognises the [code].onnx[/code] extension, gives the type [GestureModel], and refuses a file that cannot be read ([constant ERR_FILE_NOT_FOUND]) or is no model Cadenza can run ([constant ERR_FILE_CORRUPT]), saying why in the Output panel.
	</description>
	<tutorials>
		<link title="Ship your game">https://github.com/cadenza-godot/cadenza/blob/main/README.md#ship-your-game</link>
	</tutorials>
</class>
