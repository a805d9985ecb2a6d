/* lib/errors.c - status names and the per-thread last-error message. */
#include "internal.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


/* A pthread key rather than __thread keeps this plain C99. */
static pthread_key_t message_key;
static pthread_once_t message_once = PTHREAD_ONCE_INIT;
static int message_key_ok;

static void message_key_create(void)
{
    message_key_ok = pthread_key_create(&message_key, free) == 0;
}

/* The calling thread's text slots (VRC__MESSAGE_MAX bytes each): slot 0 is
 * the last error, slot 1 the warnings of the last volume load. */
char *vrc__thread_text(int slot, int create)
{
    char *msg;
    pthread_once(&message_once, message_key_create);
    if (!message_key_ok) return NULL;
    msg = (char *)pthread_getspecific(message_key);
    if (!msg && create) {
        msg = (char *)calloc(2, VRC__MESSAGE_MAX);
        if (msg && pthread_setspecific(message_key, msg) != 0) {
            free(msg);
            msg = NULL;
        }
    }
    return msg ? msg + (size_t)slot * VRC__MESSAGE_MAX : NULL;
}

static char *thread_message(int create)
{
    return vrc__thread_text(0, create);
}

vrc_result vrc__error(vrc_result rc, const char *fmt, ...)
{
    char *msg = thread_message(1);
    if (msg) {
        va_list ap, again;
        int n;
        va_start(ap, fmt);
        va_copy(again, ap);
        n = vsnprintf(msg, VRC__MESSAGE_MAX, fmt, ap);
        if (n >= VRC__MESSAGE_MAX) {
            /* Too long (a path of thousands of characters): keep the head
             * and the tail, where the reason is, eliding the middle. */
            char *full = (char *)malloc((size_t)n + 1);
            if (full && vsnprintf(full, (size_t)n + 1, fmt, again) == n) {
                static const char gap[] = " ... ";
                size_t head = VRC__MESSAGE_MAX / 2, tail = VRC__MESSAGE_MAX - 1 - head - (sizeof gap - 1);
                memcpy(msg, full, head);
                memcpy(msg + head, gap, sizeof gap - 1);
                memcpy(msg + head + sizeof gap - 1, full + n - tail, tail);
                msg[VRC__MESSAGE_MAX - 1] = '\0';
            }
            free(full);
        }
        va_end(again);
        va_end(ap);
    }
    return rc;
}

void vrc__clear_error(void)
{
    char *msg = thread_message(0);
    if (msg) msg[0] = '\0';
}

void vrc_error_clear(void)
{
    vrc__clear_error();
}

const char *vrc_error_message(void)
{
    const char *msg = thread_message(0);
    return msg ? msg : "";
}

const char *vrc_result_string(vrc_result rc)
{
    switch (rc) {
    case VRC_OK: return "VRC_OK: success";
    case VRC_EINVAL: return "VRC_EINVAL: invalid argument";
    case VRC_ENOMEM: return "VRC_ENOMEM: out of memory";
    case VRC_ELIMIT: return "VRC_ELIMIT: size limit exceeded";
    case VRC_EIO: return "VRC_EIO: input/output error";
    case VRC_EFORMAT: return "VRC_EFORMAT: malformed or corrupt data";
    case VRC_EUNSUPPORTED: return "VRC_EUNSUPPORTED: not supported by this build";
    case VRC_EVERSION: return "VRC_EVERSION: newer version than this library";
    case VRC_ECANCELLED: return "VRC_ECANCELLED: cancelled";
    case VRC_EBUFS: return "VRC_EBUFS: buffer too small";
    case VRC_EMISMATCH: return "VRC_EMISMATCH: objects do not fit together";
    case VRC_EINTERNAL: return "VRC_EINTERNAL: internal error";
    default: return "unknown status";
    }
}
