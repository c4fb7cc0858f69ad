/* mbedtls_platform_zeroize for Godot's core mbedTLS subset (MBEDTLS_PLATFORM_ZEROIZE_ALT): a memset
 * called through a volatile pointer, which the compiler may not drop as a dead store. */
#include <stddef.h>
#include <string.h>

static void *(*const volatile cadenza_memset)(void *, int, size_t) = memset;

void mbedtls_platform_zeroize(void *buf, size_t len) {
	if (len > 0) {
		cadenza_memset(buf, 0, len);
	}
}
