extends Camera3D
## The audience's view of the stage: from the front, to the pianist's right (the side the lid opens
## to, as in a hall), high enough to see the hands over the fallboard. It drifts slowly between two
## seats and back, always on the two performers, so the view lives without ever losing a joint.
## The drift runs on the frame clock (the frames' deltas), so a --fixed-fps run is the same every
## time. Its field of view is the width's, so a window of another shape still holds both.

## Where the camera is at the start (as stage.tscn places it, for the editor) and half a period
## later.
@export var seat_from := Vector3(-2.5, 2.3, 0.65)
@export var seat_to := Vector3(-2.2, 2.1, 1.0)
## The point the camera looks at, between the two performers.
@export var focus := Vector3(-0.62, 1.1, -0.5)
## Seconds from one seat to the other and back.
@export var period := 24.0

var _seconds := 0.0


func _ready() -> void:
	_place()


func _process(delta: float) -> void:
	_seconds += delta
	_place()


func _place() -> void:
	var along := 0.5 - 0.5 * cos(TAU * _seconds / period)
	look_at_from_position(seat_from.lerp(seat_to, along), focus)
