-- Replicas: several ftc-api processes on one database (docs/service.md, Replicas). The
-- replica that queues or runs a job holds it under a lease (owner, lease_until) that it
-- renews; a replica takes over a queued or running job that nobody holds (its owner stopped)
-- or whose lease ran out (its owner died). Another replica asks the owner to cancel through
-- cancel_requested. A campaign's finished cases are counted in `done` too, so that a
-- summary is one row of either table. Every change of a job's status, progress or message
-- is announced on the channel ftc_<table> (LISTEN/NOTIFY) with the job's id, for the
-- followers of its events on every replica.
ALTER TABLE campaigns
    ADD COLUMN owner TEXT,
    ADD COLUMN lease_until TIMESTAMPTZ,
    ADD COLUMN cancel_requested BOOLEAN NOT NULL DEFAULT FALSE,
    ADD COLUMN done BIGINT NOT NULL DEFAULT 0;
UPDATE campaigns SET done = (SELECT COUNT(*) FROM cases WHERE cases.campaign = campaigns.id);
ALTER TABLE benchmarks
    ADD COLUMN owner TEXT,
    ADD COLUMN lease_until TIMESTAMPTZ,
    ADD COLUMN cancel_requested BOOLEAN NOT NULL DEFAULT FALSE;
CREATE INDEX campaigns_active ON campaigns (seq) WHERE status IN ('queued', 'running');
CREATE INDEX benchmarks_active ON benchmarks (seq) WHERE status IN ('queued', 'running');
CREATE FUNCTION ftc_announce() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    PERFORM pg_notify('ftc_' || TG_TABLE_NAME, NEW.id);
    RETURN NULL;
END
$$;
CREATE TRIGGER campaigns_announce AFTER UPDATE ON campaigns FOR EACH ROW
    WHEN (OLD.status IS DISTINCT FROM NEW.status OR OLD.done IS DISTINCT FROM NEW.done
          OR OLD.message IS DISTINCT FROM NEW.message)
    EXECUTE FUNCTION ftc_announce();
CREATE TRIGGER benchmarks_announce AFTER UPDATE ON benchmarks FOR EACH ROW
    WHEN (OLD.status IS DISTINCT FROM NEW.status OR OLD.done IS DISTINCT FROM NEW.done
          OR OLD.message IS DISTINCT FROM NEW.message)
    EXECUTE FUNCTION ftc_announce();
