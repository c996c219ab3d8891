-- Benchmark runs: the request and the finished report as CBOR, the flights flown when the run stopped.
CREATE TABLE benchmarks (
    seq     BIGSERIAL PRIMARY KEY,
    id      TEXT NOT NULL UNIQUE,
    request BYTEA NOT NULL,
    total   BIGINT NOT NULL,
    status  TEXT NOT NULL,
    message TEXT,
    report  BYTEA,
    done    BIGINT NOT NULL DEFAULT 0
);
