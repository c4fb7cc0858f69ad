extends "../godot_runner/test_case.gd"
## Quits Godot in the middle of a test: exit code 0, but the suite never finishes.


func test_quits():
	get_tree().quit(0)
	await wait_frames(2)
