extends "../godot_runner/test_case.gd"
## Loops forever in its only test (busy, unlike fixture_wait.gd); run with a short --timeout.


func test_hangs():
	while true:
		pass
