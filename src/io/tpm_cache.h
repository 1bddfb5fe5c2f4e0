/* The disk cache of the tubular-potential tables (ff/tpm_table.h): one file per parameter set, keyed
 * by a hash of every parameter, written atomically, validated by a checksum on reading. */
#ifndef TN_IO_TPM_CACHE_H
#define TN_IO_TPM_CACHE_H
#include "ff/tpm_table.h"
#include <stddef.h>

/* The program's cache directory: $TUBENET_CACHE_DIR, else $HOME/.cache/tubenet (written into buffer);
 * NULL when neither is set. */
const char *tn_tpm_cache_default_dir(char *buffer, size_t size);

/* Loads the tables from cache_dir if a file with exactly these parameters exists and passes its
 * checksum; otherwise builds them (tn_tpm_table_build) and writes the file atomically, creating the
 * directory (a corrupt or mismatched file is rebuilt, never trusted; a cache that cannot be written is
 * not an error). cache_dir NULL: no caching. *from_cache and cache_path (may be NULL) tell which file
 * was used or written ("" when none). */
tn_status tn_tpm_cache_load_or_build(const tn_tpm_params *p, const char *cache_dir, tn_tpm_table *table,
                                     int *from_cache, char *cache_path, size_t cache_path_size);
#endif
