/*
** mproc.h -- the IRIX m_* parallel-programming primitives (m_fork, m_next,
** m_sync, m_lock, ...) of the paper's SGI version of VOLVIS, over POSIX
** threads (mproc.c).  The model and each primitive's semantics:
** docs/DESIGN.md, "renderer/mproc.h".
*/
#ifndef MPROC_H
#define MPROC_H

#include "pvconf.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The argument-passing macros below are written for IRIX's six. */
_Static_assert(PV_MFORK_MAXARGS == 6, "mproc.h: m_fork's macros are written for 6 arguments");

/* The type func is called through: six pointer arguments. */
typedef void (*m_func)(void *, void *, void *, void *, void *, void *);

/*
** m_set_procs -- set the number of threads of the following m_fork calls
**
**   int m_set_procs(int n);
**
** n counts every thread, the caller included (n = 1: func runs on the
** caller alone).  1 <= n <= PV_MAX_PROCS; oversubscribing the processors is
** allowed.  If the pool already holds a different number of threads, the
** next m_fork ends them and starts n-1 new ones.
**
** Returns 0, or -1 with a message if n is out of range or if an m_fork (or
** m_kill_procs) is in progress anywhere in the process: the number of
** threads cannot change under a running m_fork.  The setting is unchanged
** on failure.
*/
int m_set_procs(int n);

/*
** m_get_numprocs -- the number of threads the next (or current) m_fork uses
**
**   int m_get_numprocs(void);
**
** The last successful m_set_procs value; by default the number of online
** processors (sysconf(_SC_NPROCESSORS_ONLN)), clamped to 1..PV_MAX_PROCS.
** Inside func it is the number of threads running func.
*/
int m_get_numprocs(void);

/*
** m_fork -- run a function on every thread and wait for all of them
**
**   int m_fork(func);
**   int m_fork(func, arg1);
**   ...
**   int m_fork(func, arg1, arg2, arg3, arg4, arg5, arg6);
**
** Calls func(arg1, ..., arg6) on m_get_numprocs() threads: the caller is
** thread 0 and n-1 slave threads are the others.  Every thread gets the
** same arguments.  Returns 0 when every thread has returned from func.
**
** The arguments are pointers (the paper passes its six structures by
** pointer; an integer may travel through a cast to intptr_t).  At most
** PV_MFORK_MAXARGS (6) may be given: a seventh is a compile-time error.
** func is called with all six, the ones not given being NULL, so func may
** be declared with fewer pointer parameters (the extra arguments are
** ignored by every ABI pvolvis runs on) or with six.  func's parameters may
** be of any object-pointer type.
**
** m_fork is a macro that counts its arguments and calls m_fork_n.  The
** slaves are created by the first call and kept for the later ones; the
** pool is remade transparently if m_set_procs changed n, and made anew
** after m_kill_procs.  m_next's counter is reset to 0 and any parked slaves
** are released (m_rele_procs) before func starts.
**
** Returns -1 with a message, without calling func at all, if func is NULL,
** if called from inside func on any thread (a nested m_fork), if another
** thread's m_fork or m_kill_procs is in progress, or if a slave thread
** cannot be created (the message carries pthread_create's error text; the
** slaves made so far are ended, and a later m_fork tries again).
*/
#define m_fork(func, ...)                                                                                    \
  m_fork_n((m_func)(void (*)(void))(func),                                                                   \
           MPROC_PICK_(func, ##__VA_ARGS__, MPROC_ARGSX_, MPROC_ARGSX_, MPROC_ARGSX_, MPROC_ARGSX_,          \
                       MPROC_ARGSX_, MPROC_ARGSX_, MPROC_ARGSX_, MPROC_ARGSX_, MPROC_ARGSX_, MPROC_ARGSX_,   \
                       MPROC_ARGS6_, MPROC_ARGS5_, MPROC_ARGS4_, MPROC_ARGS3_, MPROC_ARGS2_, MPROC_ARGS1_,   \
                       MPROC_ARGS0_)(__VA_ARGS__))

/*
** m_fork_n -- m_fork with an explicit argument count
**
**   int m_fork_n(m_func func, int nargs, ...);
**
** What the m_fork macro calls: nargs (0..PV_MFORK_MAXARGS) void * values
** follow, passed to func in order, NULL for the rest.  The values must be
** of type void * exactly (m_fork converts them); nargs out of range is
** refused with -1 and a message.  Otherwise as m_fork.
*/
int m_fork_n(m_func func, int nargs, ...);

/*
** m_get_myid -- the calling thread's number
**
**   int m_get_myid(void);
**
** 0..n-1 inside func (0 for the thread that called m_fork), 0 outside any
** m_fork.
*/
int m_get_myid(void);

/*
** m_next -- the next value of the shared work counter
**
**   unsigned m_next(void);
**
** Returns 0, 1, 2, ... across all the threads of an m_fork, each value to
** exactly one caller (an atomic fetch-and-add: no lock).  The counter is
** reset to 0 by every m_fork before func starts; it wraps after UINT_MAX.
** Outside m_fork it keeps counting from where the last m_fork left it.
*/
unsigned m_next(void);

/*
** m_lock, m_unlock -- the one global lock
**
**   void m_lock(void);
**   void m_unlock(void);
**
** A mutual-exclusion lock shared by all threads (a pthread mutex: a
** waiting thread sleeps).  Not recursive: a thread must not m_lock twice.
*/
void m_lock(void);
void m_unlock(void);

/*
** m_sync -- barrier among the threads of the current m_fork
**
**   void m_sync(void);
**
** Inside func: waits until all n threads of the m_fork have called m_sync,
** then all return; reusable any number of times in one func, as long as
** every thread calls it the same number of times.  Memory written by any
** thread before its m_sync is visible to every thread after theirs.
** Outside m_fork it returns at once.
*/
void m_sync(void);

/*
** m_park_procs, m_rele_procs -- suspend and resume the slave threads
**
**   int m_park_procs(void);
**   int m_rele_procs(void);
**
** m_park_procs marks the slaves parked, for a long serial phase; here idle
** slaves always sleep (they never spin), so parking guarantees that they
** stay asleep until m_rele_procs or the next m_fork, which releases them
** itself.  Returns 0, or -1 with a message if called during an m_fork, if
** the slaves are already parked (m_park_procs) or not parked
** (m_rele_procs).
*/
int m_park_procs(void);
int m_rele_procs(void);

/*
** m_kill_procs -- end the slave threads
**
**   int m_kill_procs(void);
**
** Ends and joins every slave thread, leaving the caller alone; the next
** m_fork creates fresh ones.  Parking is cleared.  Calling it with no
** slaves is harmless.  Returns 0, or -1 with a message if called during an
** m_fork (from func, or from another thread).
*/
int m_kill_procs(void);

/* ---------------------------------------------------- for tests only */

/*
** m_threads_created -- how many slave threads have been created
**
**   long m_threads_created(void);
**
** The total since the program started: a run of m_fork calls that reuse
** the pool leaves it unchanged.
*/
long m_threads_created(void);

/*
** m_test_fail_create -- make a later slave creation fail
**
**   void m_test_fail_create(long after, int err);
**
** After `after` more successful pthread_create calls, the next one is not
** made and reports error number err instead (then injection stops).
** err = 0 cancels.  For testing m_fork's failure path.
*/
void m_test_fail_create(long after, int err);

/* ------------------------------------------------ the macros' insides */

#define MPROC_PICK_(f, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, name, ...) name
#define MPROC_ARGS0_()                                                                                   0
#define MPROC_ARGS1_(a)                                                                                  1, (void *)(a)
#define MPROC_ARGS2_(a, b)                                                                               2, (void *)(a), (void *)(b)
#define MPROC_ARGS3_(a, b, c)                                                                            3, (void *)(a), (void *)(b), (void *)(c)
#define MPROC_ARGS4_(a, b, c, d)                                                                         4, (void *)(a), (void *)(b), (void *)(c), (void *)(d)
#define MPROC_ARGS5_(a, b, c, d, e)                                                                      5, (void *)(a), (void *)(b), (void *)(c), (void *)(d), (void *)(e)
#define MPROC_ARGS6_(a, b, c, d, e, f)                                                                       \
  6, (void *)(a), (void *)(b), (void *)(c), (void *)(d), (void *)(e), (void *)(f)
#define MPROC_ARGSX_(...)                                                                                    \
  (int)(0 * sizeof(struct {                                                                                  \
          _Static_assert(0, "m_fork: more than PV_MFORK_MAXARGS (6) "                                        \
                            "arguments");                                                                    \
          int m_x;                                                                                           \
        }))

#ifdef __cplusplus
}
#endif

#endif
