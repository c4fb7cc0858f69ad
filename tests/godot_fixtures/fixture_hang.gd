extends "../godot_runner/test_case.gd"
## Loops forever in its only test; run with a short --timeout.


func test_hangs():
	while true:
		pass
