/* The mbedTLS subset Godot's core needs when the mbedtls module is off: CryptoCore's hashes, AES,
 * Base64 and its random generator (fed by OS::get_entropy, so no platform entropy source). Debian
 * strips Godot's own copy of this header with the bundled mbedTLS; this one is written from what
 * core/crypto/crypto_core.cpp calls. */
#ifndef CADENZA_GODOT_CORE_MBEDTLS_CONFIG_H
#define CADENZA_GODOT_CORE_MBEDTLS_CONFIG_H

#include <limits.h>

#define MBEDTLS_CIPHER_MODE_CBC
#define MBEDTLS_CIPHER_MODE_CFB
#define MBEDTLS_CIPHER_MODE_CTR
#define MBEDTLS_CIPHER_MODE_OFB
#define MBEDTLS_CIPHER_MODE_XTS

#define MBEDTLS_AES_C
#define MBEDTLS_BASE64_C
#define MBEDTLS_CTR_DRBG_C
#define MBEDTLS_ENTROPY_C
#define MBEDTLS_MD_C
#define MBEDTLS_MD5_C
#define MBEDTLS_SHA1_C
#define MBEDTLS_SHA224_C
#define MBEDTLS_SHA256_C

/* Entropy comes from Godot (CryptoCore adds OS::get_entropy as a source), not mbedTLS's own
 * platform code, which is not compiled here. */
#define MBEDTLS_NO_PLATFORM_ENTROPY
/* mbedtls_platform_zeroize is in godot_core_mbedtls_platform.c beside the library. */
#define MBEDTLS_PLATFORM_ZEROIZE_ALT

#endif
