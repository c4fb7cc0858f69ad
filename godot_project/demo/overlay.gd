extends CanvasLayer
## What the motion follows, on screen (the demo's --overlay): a light that flashes on each of the
## modifier's beats, a meter of the music's loudness as the modifier hears it, and the preset's
## name. Built in code; everything steps on the frame clock, so under --fixed-fps (the render) it
## draws the same frames every time. The light and the meter read as the designer panel's do.

const DesignerPanel := preload("designer_panel.gd")

## The light's box and the meter's, in the viewport's pixels (tests look there).
const LIGHT_RECT := Rect2(24, 24, 56, 56)
const METER_RECT := Rect2(96, 24, 18, 56)
const OFF_COLOR := Color(0.16, 0.13, 0.08)
const FLASH_COLOR := Color(1.0, 0.8, 0.3)
const METER_BACK_COLOR := Color(0.1, 0.1, 0.12)
const METER_COLOR := Color(0.45, 0.85, 0.55)

## How lit the beat light is now, 0 to 1 (a beat lights it by its accent).
var flash := 0.0
## The meter's fill, 0 to 1.
var level := 0.0

var _modifier: MusicGestureModifier3D
var _canvas := Control.new()


## Follows `modifier`, labelled with the preset's name.
func setup(modifier: MusicGestureModifier3D, preset_name: String) -> void:
	_modifier = modifier
	modifier.beat.connect(_on_beat)
	_canvas.set_anchors_preset(Control.PRESET_FULL_RECT)
	_canvas.mouse_filter = Control.MOUSE_FILTER_IGNORE
	_canvas.draw.connect(_draw_overlay)
	add_child(_canvas)
	var label := Label.new()
	label.text = preset_name
	label.position = Vector2(LIGHT_RECT.position.x, LIGHT_RECT.end.y + 8)
	label.add_theme_font_size_override("font_size", 22)
	label.add_theme_color_override("font_outline_color", Color.BLACK)
	label.add_theme_constant_override("outline_size", 6)
	add_child(label)


func _process(delta: float) -> void:
	flash = move_toward(flash, 0.0, DesignerPanel.BEAT_FADE_PER_SECOND * delta)
	var loudness: float = _modifier.features.loudness
	level = clampf(inverse_lerp(DesignerPanel.LOUDNESS_FLOOR_DB, 0.0, loudness), 0.0, 1.0)
	_canvas.queue_redraw()


func _on_beat(_index: int, strength: float) -> void:
	flash = 0.4 + 0.6 * strength


func _draw_overlay() -> void:
	var radius := LIGHT_RECT.size.x / 2.0
	_canvas.draw_circle(LIGHT_RECT.get_center(), radius, OFF_COLOR.lerp(FLASH_COLOR, flash))
	_canvas.draw_rect(METER_RECT, METER_BACK_COLOR)
	var filled := METER_RECT.size.y * level
	_canvas.draw_rect(
		Rect2(METER_RECT.position.x, METER_RECT.end.y - filled, METER_RECT.size.x, filled),
		METER_COLOR
	)
