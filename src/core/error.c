#include "core/error.h"
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static _Thread_local char last_message[1024];

tn_status tn_error(tn_status s, const char *fmt, ...)
{
    char message[sizeof last_message]; /* an argument may be tn_last_error() itself (adding a prefix) */
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    memcpy(last_message, message, sizeof message);
    return s;
}

void tn_error_clear(void) { last_message[0] = '\0'; }

const char *tn_last_error(void) { return last_message; }

const char *tn_status_name(tn_status s)
{
    switch (s) {
    case TN_OK: return "ok";
    case TN_ERR_INPUT: return "input error";
    case TN_ERR_IO: return "I/O error";
    case TN_ERR_NOMEM: return "out of memory";
    case TN_ERR_RANGE: return "out of range";
    case TN_ERR_NUMERIC: return "numerical error";
    case TN_ERR_CORRUPT: return "corrupt file";
    case TN_ERR_STATE: return "invalid state";
    }
    return "unknown status";
}

void tn_error_slot_init(tn_error_slot *slot)
{
    slot->status = TN_OK;
    slot->index = -1;
    slot->message[0] = '\0';
}

void tn_error_slot_record(tn_error_slot *slot, long index, tn_status status)
{
    if (status == TN_OK) return;
#pragma omp critical(tn_error_slot)
    if (slot->status == TN_OK || index < slot->index) {
        slot->status = status;
        slot->index = index;
        snprintf(slot->message, sizeof slot->message, "%s", last_message);
    }
}

tn_status tn_error_slot_raise(const tn_error_slot *slot)
{
    return slot->status == TN_OK ? TN_OK : tn_error(slot->status, "%s", slot->message);
}
