// Debian's libfastrtps 2.9.1 deletes its StatisticsReaderImpl through a base of another size
// (inside RTPSReader::~RTPSReader), which ASan reports as new-delete-type-mismatch and aborts on
// every reader deletion. The fault is the library's: every sanitized program that uses Fast DDS
// compiles this file in, so the check is off by default (ASAN_OPTIONS can still turn it on).
#if defined(__SANITIZE_ADDRESS__)
extern "C" const char* __asan_default_options() { return "new_delete_type_mismatch=0"; }
#endif
