/* Status + message recording (thread-local); modules call tn_error(), the CLI prints tn_last_error(). */
#ifndef TN_CORE_ERROR_H
#define TN_CORE_ERROR_H
#include "tubenet/tubenet.h"

/* Records a printf-style message and returns the status, so code can `return tn_error(...)`. */
tn_status tn_error(tn_status s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void tn_error_clear(void);

#define TN_TRY(expr) do { tn_status tn_try_s_ = (expr); if (tn_try_s_ != TN_OK) return tn_try_s_; } while (0)
#endif
