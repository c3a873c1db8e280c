-- Content hashes name their algorithm: "blake3:<hex>" for new ingestions (BLAKE3 is three times
-- the speed of SHA-256 on channel files); the SHA-256 values of earlier catalogs become
-- "sha256:<hex>" and are still compared as SHA-256, so re-ingesting unchanged content is a skip.
-- Units and descriptions: sql/registry/0005_content_hash.csv.
ALTER TABLE tests RENAME COLUMN content_sha256 TO content_hash;
ALTER TABLE tests RENAME COLUMN source_sha256 TO source_hash;
UPDATE tests SET content_hash = 'sha256:' || content_hash WHERE content_hash IS NOT NULL;
UPDATE tests SET source_hash = 'sha256:' || source_hash WHERE source_hash IS NOT NULL;
ALTER TABLE stiffness RENAME COLUMN source_sha256 TO source_hash;
UPDATE stiffness SET source_hash = 'sha256:' || source_hash WHERE source_hash IS NOT NULL;
ALTER TABLE barrier_summary RENAME COLUMN source_sha256 TO source_hash;
UPDATE barrier_summary SET source_hash = 'sha256:' || source_hash WHERE source_hash IS NOT NULL;
