/* glibc saves/sets/restores round-to-nearest (and x87 53-bit precision) around sin/cos.
   The twins always run in the default round-to-nearest SSE2 mode, so this is a no-op. */
#define SET_RESTORE_ROUND_53BIT(RM) ((void)0)
