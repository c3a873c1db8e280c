-- reason: derived stiffness rows must come from the test as it is catalogued now; a test re-ingested with other content (ingest --force) or removed leaves stale rows until `pycrash-data derive` runs again
SELECT 'stiffness' AS derived_table, s.test_no, s.vehicle_no, s.params, s.source_hash, t.content_hash
FROM stiffness s LEFT JOIN tests t USING (test_no)
WHERE t.test_no IS NULL OR s.source_hash IS DISTINCT FROM t.content_hash
UNION ALL
SELECT 'barrier_summary', b.test_no, b.vehicle_no, b.params, b.source_hash, t.content_hash
FROM barrier_summary b LEFT JOIN tests t USING (test_no)
WHERE t.test_no IS NULL OR b.source_hash IS DISTINCT FROM t.content_hash
ORDER BY test_no;
