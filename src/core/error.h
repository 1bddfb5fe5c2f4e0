/* Status + message recording (thread-local); modules call tn_error(), the CLI prints tn_last_error(). */
#ifndef TN_CORE_ERROR_H
#define TN_CORE_ERROR_H
#include "tubenet/tubenet.h"

/* Records a printf-style message and returns the status, so code can `return tn_error(...)`. */
tn_status tn_error(tn_status s, const char *fmt, ...) TN_PRINTF_FORMAT(2, 3);
void tn_error_clear(void);

/* An error raised in a worker thread: the message is the worker's (thread-local), so the worker records
 * its failure in a slot shared with the caller, which raises it after the parallel region. Of several
 * failures the one of the lowest work index is kept: the error reported does not depend on the thread
 * count or on timing. */
typedef struct {
    tn_status status;
    long index;
    char message[1024];
} tn_error_slot;
void tn_error_slot_init(tn_error_slot *slot);
/* Records status (with the calling thread's last message) for work item `index`; thread-safe. */
void tn_error_slot_record(tn_error_slot *slot, long index, tn_status status);
/* The recorded failure, raised in the calling thread (TN_OK when none). */
tn_status tn_error_slot_raise(const tn_error_slot *slot);

#define TN_TRY(expr) do { tn_status tn_try_s_ = (expr); if (tn_try_s_ != TN_OK) return tn_try_s_; } while (0)
#endif
