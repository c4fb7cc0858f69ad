extends "../godot_runner/test_case.gd"
## Waits forever in its only test, on a semaphore nothing posts; run with a short --timeout.


func test_waits():
	Semaphore.new().wait()
