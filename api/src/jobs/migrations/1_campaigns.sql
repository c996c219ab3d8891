-- Campaigns and their finished cases, keyed by (campaign, case index): a case is stored
-- once however often it is delivered. The counts and sums of the aggregates (the tally,
-- CBOR) live in the campaign's row; the metric channels and the badness of each case are
-- columns with an index each, for the order statistics. A NaN is stored as NULL, as SQLite does.
CREATE TABLE campaigns (
    seq        BIGSERIAL PRIMARY KEY,
    id         TEXT NOT NULL UNIQUE,
    spec       BYTEA NOT NULL,
    total      BIGINT NOT NULL,
    status     TEXT NOT NULL,
    message    TEXT,
    tally      BYTEA,
    dispatched BOOLEAN NOT NULL DEFAULT FALSE
);
CREATE TABLE cases (
    campaign TEXT NOT NULL REFERENCES campaigns(id) ON DELETE CASCADE,
    idx      BIGINT NOT NULL,
    outcome  BYTEA NOT NULL,
    success  BOOLEAN NOT NULL,
    badness  DOUBLE PRECISION,
    "rms_error_V"         DOUBLE PRECISION,
    "rms_error_gamma"     DOUBLE PRECISION,
    "rms_error_chi"       DOUBLE PRECISION,
    "max_abs_error_V"     DOUBLE PRECISION,
    "max_abs_error_gamma" DOUBLE PRECISION,
    "max_abs_error_chi"   DOUBLE PRECISION,
    "iae_V"               DOUBLE PRECISION,
    "iae_gamma"           DOUBLE PRECISION,
    "iae_chi"             DOUBLE PRECISION,
    PRIMARY KEY (campaign, idx)
);
CREATE INDEX cases_badness ON cases (campaign, success, badness DESC NULLS LAST, idx);
CREATE INDEX "cases_rms_error_V" ON cases (campaign, "rms_error_V") WHERE "rms_error_V" IS NOT NULL;
CREATE INDEX "cases_rms_error_gamma" ON cases (campaign, "rms_error_gamma") WHERE "rms_error_gamma" IS NOT NULL;
CREATE INDEX "cases_rms_error_chi" ON cases (campaign, "rms_error_chi") WHERE "rms_error_chi" IS NOT NULL;
CREATE INDEX "cases_max_abs_error_V" ON cases (campaign, "max_abs_error_V") WHERE "max_abs_error_V" IS NOT NULL;
CREATE INDEX "cases_max_abs_error_gamma" ON cases (campaign, "max_abs_error_gamma") WHERE "max_abs_error_gamma" IS NOT NULL;
CREATE INDEX "cases_max_abs_error_chi" ON cases (campaign, "max_abs_error_chi") WHERE "max_abs_error_chi" IS NOT NULL;
CREATE INDEX "cases_iae_V" ON cases (campaign, "iae_V") WHERE "iae_V" IS NOT NULL;
CREATE INDEX "cases_iae_gamma" ON cases (campaign, "iae_gamma") WHERE "iae_gamma" IS NOT NULL;
CREATE INDEX "cases_iae_chi" ON cases (campaign, "iae_chi") WHERE "iae_chi" IS NOT NULL;
