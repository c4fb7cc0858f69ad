/* The platform functions of Godot's core mbedTLS subset, which leaves mbedTLS's own
 * platform_util.c out (MBEDTLS_PLATFORM_ZEROIZE_ALT): a memset called through a volatile pointer,
 * which the compiler may not drop as a dead store, and the zeroing free md.c calls. */
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

static void *(*const volatile cadenza_memset)(void *, int, size_t) = memset;

void mbedtls_platform_zeroize(void *buf, size_t len) {
	if (len > 0) {
		cadenza_memset(buf, 0, len);
	}
}

/* mbedTLS allocates with calloc and frees with free here (no MBEDTLS_PLATFORM_MEMORY). */
void mbedtls_zeroize_and_free(void *buf, size_t len) {
	if (buf != NULL) {
		mbedtls_platform_zeroize(buf, len);
	}
	free(buf);
}
