//! Step 8 (stub until written below).
